#pragma once
// The scaffolding shared by the central cohesive laws for equal spheres (van_der_waals,
// born_repulsion; docs/interactions.md): the Hamaker constant of the scene, a cut-off gap, the
// overlap guard, the equal-radius check and the per-step pair loop. A law derives from
// CentralLaw<Law> and provides
//   double law(double r, double R) const;                      // normal force on j, N (analysis)
//   double law_over_r(double r, double R, double inv_R) const;  // the same divided by r (per pair)
// each evaluating the gap no smaller than min_gap_rel_ (the overlap guard). The loop is templated on the law: no virtual
// call per pair.

#include "aggflow/components.hpp"
#include "aggflow/error.hpp"
#include "aggflow/params.hpp"
#include "aggflow/pair_kernel.hpp"

#include <fmt/format.h>
#include <spdlog/logger.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <string>

namespace aggflow {

template <class Law>
class CentralLaw : public InteractionModel {
 public:
  /// Declare `cutoff_gap_rel` (with the law's default and the reason for it) and `min_gap_rel`.
  static void declare_cutoff_and_guard(ParamDecl& d, double cutoff_default, const std::string& cutoff_reason) {
    d.real("cutoff_gap_rel", cutoff_default, "1",
           "largest surface gap where the force acts, as a fraction of Rp (" + cutoff_reason + ")")
        .positive();
    d.real("min_gap_rel", 1e-4, "1", "overlap guard: below this gap (fraction of Rp) the force is evaluated at this gap")
        .positive();
  }

  /// `name`: the component's registered name (messages); `guard_hint`: what a guarded pair means.
  CentralLaw(const Params& p, const Scene& s, std::string name, std::string guard_hint)
      : block_(p.block.empty() ? std::string("interactions") : p.block),
        name_(std::move(name)),
        guard_hint_(std::move(guard_hint)),
        log_(s.log),
        hamaker_(s.physics.hamaker),
        cutoff_rel_(p.real("cutoff_gap_rel")),
        min_gap_rel_(p.real("min_gap_rel")) {
    if (!(hamaker_ > 0.0))
      throw ConfigError(block_, fmt::format("{}: the Hamaker constant particles.hamaker must be > 0 J, got {:g}", name_,
                                            hamaker_));
    if (min_gap_rel_ >= cutoff_rel_)
      throw ConfigError(block_, fmt::format("{}: min_gap_rel must be smaller than cutoff_gap_rel", name_));
  }

  unsigned hooks() const override { return kHookForce | kHookCommit; }

  double cutoff_gap(double ri, double rj) const override {
    require_equal_pair(ri, rj, name_);
    return cutoff_rel_ * ri;
  }

  double normal_force(double r, double ri, double rj) const override {
    require_equal_pair(ri, rj, name_);
    if (r - 2.0 * ri > cutoff_rel_ * ri) return 0.0;
    return self().law(r, ri);
  }

  void setup(const Scene&, const ParticleState& s) override { require_equal_radii(s, name_, block_); }

  void add_forces(const ParticleState& s, const PairView& pairs, ForceAccumulator& acc, const Clock&) const override {
    const double hmin = min_gap_rel_;
    std::size_t guarded = 0;
    const Law& law = self();
    add_central_pair_forces(s, pairs.pairs, acc, cutoff_rel_, [&](double r, double R, double inv_R) {
      guarded += (r - 2.0 * R) < hmin * R;
      return law.law_over_r(r, R, inv_R);
    });
    if (pairs.tally) pairs.tally->count[0] += guarded;
  }

  /// K = F'(r) n n^T + F/r (I - n n^T) per pair within the cut-off: the geometry exactly, F'(r) of
  /// the scalar law by a central difference (docs/interactions.md, "Derivatives").
  bool add_position_jacobian(const ParticleState& s, const PairView& pv, JacobianBlocks& out) const override {
    const Law& law = self();
    for (const Pair& p : pv.pairs) {
      const double R = s.radius[p.i];
      const Eigen::Vector3d d = s.x[p.j] - s.x[p.i];
      const double r = d.norm();
      if (r - 2.0 * R > cutoff_rel_ * R) continue;
      const Eigen::Vector3d n = d / r;
      const double h = 1e-6 * std::max(r - 2.0 * R, min_gap_rel_ * R);
      const double dF = (law.law(r + h, R) - law.law(r - h, R)) / (2.0 * h);
      const Eigen::Matrix3d nn = n * n.transpose();
      const Eigen::Matrix3d K = dF * nn + (law.law(r, R) / r) * (Eigen::Matrix3d::Identity() - nn);
      out.blocks.push_back({p.j, p.j, K});
      out.blocks.push_back({p.j, p.i, -K});
      out.blocks.push_back({p.i, p.i, K});
      out.blocks.push_back({p.i, p.j, -K});
    }
    return true;
  }

  void commit(const ParticleState&, const PairView&, const Tally& t, const Clock& c) override {
    if (t.count[0] && !guarded_) {
      auto& log = log_ ? *log_ : *spdlog::default_logger();
      log.warn("{}: at step {} a pair came closer than min_gap_rel = {:g} Rp; the force is evaluated at that gap ({})",
               name_, c.step, min_gap_rel_, guard_hint_);
    }
    guarded_ += t.count[0];
  }

  void save(const StateArchive::Scope& a) const override { a.put_int("overlap_guard_evaluations", static_cast<std::int64_t>(guarded_)); }
  void restore(const StateArchive::Scope& a) override {
    guarded_ = static_cast<std::size_t>(a.integer("overlap_guard_evaluations"));
  }

  double hamaker() const { return hamaker_; }

 protected:
  /// Summary entries common to the laws.
  nlohmann::json common_summary() const {
    return {{"cutoff_gap_rel", cutoff_rel_}, {"overlap_guard_evaluations", guarded_}};
  }

  std::string block_, name_, guard_hint_;
  std::shared_ptr<spdlog::logger> log_;
  double hamaker_;
  double cutoff_rel_;
  double min_gap_rel_;
  std::size_t guarded_ = 0;  ///< pairs of accepted steps where the overlap guard applied

 private:
  const Law& self() const { return static_cast<const Law&>(*this); }
};

}  // namespace aggflow
