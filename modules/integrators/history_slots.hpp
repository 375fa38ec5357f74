#pragma once
// The contact history in an implicit integrator's state vector (docs/integrators.md, "overdamped"):
// for every interaction that declares a continuous form of its history, a table of slots keyed by
// the pair, one slot per pair near forming history, and free slots for more; the events of the
// existence gap (history formed, removed; a pair that chatters there is held); and the loops that
// hand the slots to each law (unpack, rates, roots, events). Knows no law: each one's variables,
// rates and cap rule are its HistoryDynamics (aggflow/history_state.hpp).
//
// Layout of the state vector: the particles' rows (ns of them), then each law's slots, width()
// doubles each. Slots are keyed by the pair, so a neighbour rebuild changes no index; taking a free
// slot changes nothing in the ODE (it holds zero with zero rate). The table is compacted (and the
// solver restarted) only when no slot is free.

#include "aggflow/history_state.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace aggflow::modules {

class HistoryState {
 public:
  static constexpr std::uint32_t kNoSlot = HistorySlots::kNoSlot;
  static constexpr std::uint64_t kNoPair = ~std::uint64_t(0);
  /// A pair (i, j) as one key: i in the high 32 bits, j in the low.
  static std::uint64_t pair_key(std::uint32_t i, std::uint32_t j) { return (std::uint64_t(i) << 32) | j; }
  static constexpr long kChatterSteps = 20;
  /// Pairs this close to contact count as stiff where no law has history (the preconditioner).
  static constexpr double kContactGap = 1e-9;

  /// One law's slots.
  struct Law {
    HistoryDynamics* form = nullptr;
    std::unique_ptr<HistoryJacobian> jacobian;  ///< the law's analytic blocks, or finite differences
    bool finite_differences = false;            ///< the law gives no analytic blocks
    std::size_t width = 0, cap = 0, y0 = 0;     ///< doubles per slot, slots, first row in y
    std::size_t roots = 0, g0 = 0;               ///< the law's roots per slot, first root of its slots
    double gap = 0.0, margin = 0.0;              ///< existence gap; pairs within gap + margin get a slot, m
    std::string block;                           ///< the law's config block, interactions[k]
    std::unordered_map<std::uint64_t, std::uint32_t> slot_of;
    std::vector<std::uint32_t> pair_slot;  ///< slot of each pair of the neighbour list
    std::vector<std::uint64_t> slot_pair;  ///< pair (key) of each slot; kNoPair: free
    std::vector<std::uint32_t> free_slots;
    std::vector<std::uint8_t> mode;        ///< per slot: the law's discrete mode
    std::vector<long> last_separation;     ///< per slot: the internal step of its last removal
    std::vector<char> held;                ///< per slot, until the output time: its existence root held
    HistorySlots view(const std::vector<Pair>& pairs) {
      return {&pairs, pair_slot.data(), mode.data(), cap};
    }
  };

  /// The laws of `models` that keep history (each with a continuous form: the kernel checked it),
  /// with their scales; `ns` rows of particle state come first.
  void bind(const std::vector<InteractionModel*>& models, const HistoryScales& scales, std::size_t ns,
            double velocity_scale);  // (gamma-dot Rp, m/s: the finite differences' scale)
  bool empty() const { return laws_.empty(); }
  std::vector<Law>& laws() { return laws_; }
  const std::vector<Law>& laws() const { return laws_; }
  std::size_t size() const { return ns_ + slots_size_; }
  std::size_t slots() const;  ///< all laws' slots
  /// Pairs within this surface gap are the stiff contacts of the preconditioner, m.
  double stiff_gap() const;

  /// Slots for the pairs within a law's gap + margin at positions x (a pair keeps its slot once it
  /// has one). False when a law has none left (the caller restarts with a compacted table).
  bool assign(const std::vector<Pair>& pairs, const std::vector<Eigen::Vector3d>& x, const std::vector<double>& radius);
  /// A new table: slots for the pairs within the margins at x, and free slots for more (size()
  /// is then the new state's size).
  void compact(const std::vector<Pair>& pairs, const std::vector<Eigen::Vector3d>& x, const std::vector<double>& radius);
  /// The new table's slots in y (sized size()), each one's state and mode from `load(law, pair,
  /// slot, mode)` (false: zero); then the slots of the pairs.
  using Loader = std::function<bool(std::size_t law, std::size_t pair, double* slot, std::uint8_t& mode)>;
  void fill(const std::vector<Pair>& pairs, const std::vector<Eigen::Vector3d>& x, const std::vector<double>& radius,
            double* y, const Loader& load);
  /// A loader from the solver's own state y and the table as it is now (a copy: compact() may follow).
  Loader from_state(const double* y) const;

  /// The history rows of a force evaluation from the slots (every law's columns).
  void unpack(const ParticleState& trial, const std::vector<Pair>& pairs, const double* y, ContactHistory& h);
  /// Every law's slot rates.
  void rates(const HistoryKinematics& k, const std::vector<Pair>& pairs, const double* y, double* ydot);
  /// Root functions: per slot the law's, then the existence gap crossing either way.
  std::size_t roots() const { return roots_; }
  void root_functions(const std::vector<Pair>& pairs, const double* y, const std::vector<double>& radius, double* g);
  void root_directions(std::vector<int>& dir) const;
  /// Act on the roots found: the laws' events, then the existence gap (a removed history is zero; a
  /// pair that is removed again within kChatterSteps internal steps is held until the output time).
  void act_on_roots(const std::vector<Pair>& pairs, const int* found, double* y, long steps_now);
  /// At a (re)start: the laws' events that stand already.
  void on_start(const std::vector<Pair>& pairs, double* y);
  /// Release the held roots (at each output step).
  void release_holds();
  /// The committed history: pairs beyond a law's gap have none (as in the explicit update).
  void commit(const ParticleState& s, const std::vector<Pair>& pairs, ContactHistory& h);

  long separations = 0, formations = 0, holds = 0;  ///< existence events

 private:
  void layout();
  std::vector<Law> laws_;
  std::vector<std::vector<std::uint32_t>> keep_;  // per law: the pairs compact() gave a slot
  std::size_t ns_ = 0, slots_size_ = 0, roots_ = 0;
};

}  // namespace aggflow::modules
