#pragma once
// The tables of the lattice's collision operators and z boundaries (docs/lbm.md, "Adding a collision
// operator or a boundary"): a name -> what builds it, with a one-line summary and where it came from
// ("built-in" or the plugin's origin, as in the component registries), in registration order. The
// `lbm` and `lbm_ibm` flows take the allowed values of `collision` and `boundary` from them.
//
// The built-ins are registered on first use. A plugin adds one in its aggflow_plugin_register:
//   aggflow::lbm::add_collision<MyOp>(*r, "my_op", "one line");   // solver_kernel.hpp
//   aggflow::lbm::add_boundary(*r, "my_boundary", "one line", std::make_shared<MyBoundary>());
// The tables are process-wide (as loaded plugins are); `r` gives the entry its origin.

#include "aggflow/registry.hpp"
#include "modules/flow/lbm/boundaries.hpp"

#include <memory>
#include <string>
#include <vector>

namespace aggflow::lbm {

class LatticeSolver;
struct SolverSpec;

/// Builds the solver of one collision operator, in the storage spec.precision names.
using SolverFactory = std::unique_ptr<LatticeSolver> (*)(const SolverSpec&);

struct CollisionEntry {
  std::string name, summary, origin;
  std::shared_ptr<void> library;  ///< keeps a plugin's library loaded while registered
  SolverFactory create = nullptr;
};

struct BoundaryEntry {
  std::string name, summary, origin;
  std::shared_ptr<void> library;
  std::shared_ptr<const LatticeBoundary> boundary;
};

/// Named entries in registration order; `what` names them in messages ("collision operator").
template <class Entry>
class LatticeTable {
 public:
  explicit LatticeTable(const char* what) : what_(what) {}

  /// Throws PluginError when the name is taken.
  void add(Entry e) {
    if (const Entry* old = find(e.name))
      throw PluginError(fmt::format("duplicate lbm {} '{}': already registered by {}, registered again by {}", what_,
                                    e.name, old->origin, e.origin));
    entries_.push_back(std::move(e));
  }
  const Entry* find(const std::string& name) const {
    for (const auto& e : entries_)
      if (e.name == name) return &e;
    return nullptr;
  }
  /// The entry, or Error with unknown_message().
  const Entry& get(const std::string& name) const {
    if (const Entry* e = find(name)) return *e;
    throw Error(unknown_message(name));
  }
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& e : entries_) n.push_back(e.name);
    return n;
  }
  /// "lbm: unknown collision operator 'x'; valid: a (built-in), b (plugin ...); did you mean 'a'?"
  std::string unknown_message(const std::string& name) const {
    std::string s = fmt::format("lbm: unknown {} '{}'; valid: ", what_, name);
    for (std::size_t k = 0; k < entries_.size(); ++k)
      s += fmt::format("{}{} ({})", k ? ", " : "", entries_[k].name, entries_[k].origin);
    if (entries_.empty()) s += "(none registered)";
    if (auto g = did_you_mean(name, names()); !g.empty()) s += fmt::format("; did you mean '{}'?", g);
    return s;
  }
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  const char* what_;
  std::vector<Entry> entries_;
};

using CollisionTable = LatticeTable<CollisionEntry>;
using BoundaryTable = LatticeTable<BoundaryEntry>;

/// The process-wide tables, with the built-ins registered on first use.
const CollisionTable& collision_operators();
const BoundaryTable& lattice_boundaries();

/// Their names, in registration order (the built-ins first).
inline std::vector<std::string> collision_names() { return collision_operators().names(); }
inline std::vector<std::string> boundary_names() { return lattice_boundaries().names(); }

/// Register a collision operator's solver factory (add_collision<Op> in solver_kernel.hpp builds
/// the factory from the operator) or a boundary, stamped with the origin of `r` (a plugin's while it
/// registers, else "built-in").
void add_collision_factory(const Registries& r, const std::string& name, const std::string& summary,
                           SolverFactory create);
void add_boundary(const Registries& r, const std::string& name, const std::string& summary,
                  std::shared_ptr<const LatticeBoundary> boundary);

/// The built-in boundaries (boundaries.cpp).
void register_builtin_boundaries(BoundaryTable& t);

}  // namespace aggflow::lbm
