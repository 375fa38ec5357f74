#include "modules/interactions/tangential_spring.hpp"

#include "modules/capabilities/param_roles.hpp"
#include "modules/interactions/tangential_spring_history.hpp"

#include "aggflow/error.hpp"

#include <algorithm>

namespace aggflow::modules {

void TangentialSpring::declare(ParamDecl& d) {
  d.real("k_t", 2.5e-4, "N/m", "tangential spring constant k_t of the sliding and bending springs")
      .positive()
      .role(roles::kTangentialStiffness);
  d.real("d_max_rel", 0.02, "1",
         "critical elongation d_max as a fraction of the particle diameter; (Ft)max = k_t d_max")
      .positive()
      .role(roles::kCriticalElongationRel);
  d.real("bond_gap_m", 1.0e-9, "m",
         "a spring is created when the surface gap falls below this and removed when it rises above it")
      .positive();
  d.boolean("bending", true, "add the bending (rolling) spring against relative rotation");
  d.real("bending_lever_rel", 2.0, "1",
         "lever of the bending spring as a multiple of the radius (2: the rod between the centres, eq. 13)")
      .positive();
  d.string("form", "two_spring",
           "the elastic elements of a bond: two_spring (the study's two springs xi_ij, xi_ji of eq. 11, each capped at "
           "d_max: sliding 2 k_t and bending k_t/2, one budget for both, so a sliding pair resists up to 2 k_t d_max) "
           "or split (a sliding spring k_t and a bending spring k_t, each capped at d_max, so the tangential force "
           "never exceeds k_t d_max; for comparison); docs/interactions.md §4.6")
      .choices({"split", "two_spring"})
      .role(roles::kTangentialForm);
  d.string("signs", "conserving",
           "conserving (restoring loads that balance momentum and angular momentum) or printed (the study's eqs. "
           "12-13 read as the loads on j: anti-restoring and not conserving, for comparison only; needs form "
           "two_spring; docs/interactions.md §4.1)")
      .choices({"conserving", "printed"});
  d.string("lever", "contact",
           "lever of the sliding spring from the centres: contact (the contact point, a_i + a_j = r: rigid motion "
           "leaves the spring unloaded, angular momentum is conserved) or printed (the radii, 2Rp in all, as in the "
           "study's eq. 11: a rigid rotation loads the spring at (r - 2Rp) Omega; docs/interactions.md §4.6)")
      .choices({"contact", "printed"});
  d.string("cap_mode", "slide",
           "what a spring does at the critical elongation d_max: slide (it stops elongating and slides at its cap, "
           "perfectly plastic), reset (it is replaced by an unloaded spring anchored at the current configuration) or "
           "lose (the pair keeps its normal bond but has no springs until it separates beyond bond_gap_m); "
           "docs/interactions.md §4.4")
      .choices({"slide", "reset", "lose"});
}

TangentialSpring::TangentialSpring(const Params& p, const Scene& s) {
  st_.k_t = p.real("k_t");
  st_.d_max_rel = p.real("d_max_rel");
  st_.bond_gap = p.real("bond_gap_m");
  st_.bending = p.boolean("bending");
  st_.bending_lever_rel = p.real("bending_lever_rel");
  st_.form = p.str("form") == "two_spring" ? spring::Form::two_spring : spring::Form::split;
  st_.printed_signs = p.str("signs") == "printed";
  if (st_.printed_signs && st_.form != spring::Form::two_spring)
    throw ConfigError(p.item("signs")->mark.str(),
                      "tangential_spring: signs 'printed' are the study's eqs. 12-13, written for its two springs; "
                      "it needs form: two_spring (allowed with form split: signs conserving)");
  st_.printed_lever = p.str("lever") == "printed";
  const std::string mode = p.str("cap_mode");
  st_.cap_mode = mode == "reset" ? spring::CapMode::reset : mode == "lose" ? spring::CapMode::lose : spring::CapMode::slide;
  // Stability: the integrators turn tangential_stiffness() into a rotational stiffness with lever
  // 2Rp (modules/integrators). Sliding (lever Rp) and bending (lever L Rp) together act on a
  // relative rotation with Rp^2 (k_slide + k_bend L^2): report max(k_slide, (k_slide + k_bend L^2)/4)
  // so that the bound covers both (docs/interactions.md §4.5).
  radius_ = s.physics.particle_radius;
  const double L = st_.bending ? st_.bending_lever_rel : 0.0;
  stiffness_eq_ = std::max(st_.k_slide(), (st_.k_slide() + st_.k_bend() * L * L) / 4.0);
  continuous_ = std::make_unique<TangentialSpringHistory>(st_);
}

TangentialSpring::~TangentialSpring() = default;

void TangentialSpring::bind_history(std::size_t offset) {
  offset_ = offset;
  continuous_->bind(offset);
}

HistoryDynamics& TangentialSpring::continuous_history() { return *continuous_; }

double TangentialSpring::cutoff_gap(double, double) const { return st_.bond_gap; }

namespace {
template <bool Advance, bool Events>
void spring_loop(const ParticleState& s, const PairView& pv, ForceAccumulator& acc, const Clock& c,
                 const spring::Settings& st, std::size_t offset) {
  std::size_t bonded = 0, capped = 0;
  const auto& pairs = pv.pairs;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto i = pairs[k].i, j = pairs[k].j;
    spring::Load load;
    unsigned change = spring::kNone;
    const bool on = spring::update<Advance>(pv.history.row(k) + offset, Advance ? pv.next->row(k) + offset : nullptr,
                                            s.x[i], s.x[j], s.radius[i], s.radius[j], s.v[i], s.v[j], s.omega[i],
                                            s.omega[j], c.dt, st, load, &change);
    if constexpr (Events) {
      if (change == spring::kFormed) pv.events->push_back({PairEvent::BondFormed, i, j});
      else if (change == spring::kBroken) pv.events->push_back({PairEvent::BondBroken, i, j});
      else if (change == spring::kCapped || change == spring::kLost) pv.events->push_back({PairEvent::SpringCapped, i, j});
    }
    if (!on) continue;
    ++bonded;
    capped += change == spring::kCapped || change == spring::kLost;
    acc.gamma[j] += load.f_j;
    acc.gamma[i] -= load.f_j;
    acc.gamma_rot[i] += load.t_i;
    acc.gamma_rot[j] += load.t_j;
  }
  if (pv.tally) pv.tally->count[0] += bonded, pv.tally->count[1] += capped;
}
}  // namespace

void TangentialSpring::add_forces(const ParticleState& s, const PairView& pv, ForceAccumulator& acc, const Clock& c) const {
  if (!pv.next) return spring_loop<false, false>(s, pv, acc, c, st_, offset_);
  if (pv.events) return spring_loop<true, true>(s, pv, acc, c, st_, offset_);
  spring_loop<true, false>(s, pv, acc, c, st_, offset_);
}

void TangentialSpring::commit(const ParticleState&, const PairView&, const Tally& t, const Clock&) {
  bonded_ = t.count[0];
  max_bonded_ = std::max(max_bonded_, bonded_);
  capped_steps_ += t.count[1];
}

void TangentialSpring::save(const StateArchive::Scope& a) const {
  a.put("counts", std::vector<std::int64_t>{static_cast<std::int64_t>(bonded_), static_cast<std::int64_t>(max_bonded_),
                                            static_cast<std::int64_t>(capped_steps_)});
  a.put("continuous_form_events", continuous_->counters());  // the implicit integrator's cap events
}

void TangentialSpring::restore(const StateArchive::Scope& a) {
  const auto& n = a.ints("counts", 3);
  bonded_ = static_cast<std::size_t>(n[0]);
  max_bonded_ = static_cast<std::size_t>(n[1]);
  capped_steps_ = static_cast<std::size_t>(n[2]);
  continuous_->set_counters(a.ints("continuous_form_events", 2));
}

void TangentialSpring::summary(nlohmann::json& j) const {
  j["tangential_spring"] = {
      {"bonded_pairs", bonded_},
      {"max_bonded_pairs", max_bonded_},
      {"capped_spring_updates", capped_steps_},
      {"ft_max_N", st_.k_t * st_.d_max_rel * 2.0 * radius_},  // (Ft)max = k_t d_max at Rp (nominal, the study's table)
      // the largest sliding force a bond carries: k_t d_max (split) or 2 k_t d_max (two springs at their caps)
      {"sliding_force_cap_N", st_.k_slide() * st_.d_max_rel * 2.0 * radius_},
      {"form", st_.form == spring::Form::two_spring ? "two_spring" : "split"},
      {"signs", st_.printed_signs ? "printed" : "conserving"},
      {"lever", st_.printed_lever ? "printed" : "contact"},
      {"equivalent_stiffness_N_per_m", stiffness_eq_},
  };
}

}  // namespace aggflow::modules
