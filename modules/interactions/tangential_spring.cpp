#include "modules/interactions/tangential_spring.hpp"

#include <algorithm>

namespace aggflow::modules {

void TangentialSpring::declare(ParamDecl& d) {
  d.real("k_t", 2.5e-4, "N/m", "tangential spring constant k_t of the sliding and bending springs")
      .positive()
      .role(ParamRole::TangentialStiffness);
  d.real("d_max_rel", 0.02, "1",
         "critical elongation d_max as a fraction of the particle diameter; (Ft)max = k_t d_max")
      .positive()
      .role(ParamRole::CriticalElongationRel);
  d.real("bond_gap_m", 1.0e-9, "m",
         "a spring is created when the surface gap falls below this and removed when it rises above it")
      .positive();
  d.boolean("bending", true, "add the bending (rolling) spring against relative rotation");
  d.real("bending_lever_rel", 2.0, "1",
         "lever of the bending spring as a multiple of the radius (2: the rod between the centres, eq. 13)")
      .positive();
  d.string("cap_mode", "slide",
           "what a spring does at the critical elongation d_max: slide (it stops elongating and slides at "
           "(Ft)max = k_t d_max, perfectly plastic) or reset (it is replaced by an unloaded spring anchored at the "
           "current configuration; docs/interactions.md §4.4)")
      .choices({"slide", "reset"});
}

TangentialSpring::TangentialSpring(const Params& p, const Scene& s) {
  st_.k_t = p.real("k_t");
  st_.d_max_rel = p.real("d_max_rel");
  st_.bond_gap = p.real("bond_gap_m");
  st_.bending = p.boolean("bending");
  st_.bending_lever_rel = p.real("bending_lever_rel");
  st_.cap_reset = p.str("cap_mode") == "reset";
  // Stability: the integrators turn tangential_stiffness() into a rotational stiffness with lever
  // 2Rp (modules/integrators). Sliding (lever Rp) and bending (lever L Rp) together act on a
  // relative rotation with k_t Rp^2 (1 + L^2): report k_t max(1, (1 + L^2)/4) so that the bound
  // covers both (docs/interactions.md §4.5).
  radius_ = s.physics.particle_radius;
  const double L = st_.bending ? st_.bending_lever_rel : 0.0;
  stiffness_eq_ = st_.k_t * std::max(1.0, (1.0 + L * L) / 4.0);
}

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
      else if (change == spring::kCapped) pv.events->push_back({PairEvent::SpringCapped, i, j});
    }
    if (!on) continue;
    ++bonded;
    capped += change == spring::kCapped;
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
}

void TangentialSpring::restore(const StateArchive::Scope& a) {
  const auto& n = a.ints("counts", 3);
  bonded_ = static_cast<std::size_t>(n[0]);
  max_bonded_ = static_cast<std::size_t>(n[1]);
  capped_steps_ = static_cast<std::size_t>(n[2]);
}

void TangentialSpring::summary(nlohmann::json& j) const {
  j["tangential_spring"] = {
      {"bonded_pairs", bonded_},
      {"max_bonded_pairs", max_bonded_},
      {"capped_spring_updates", capped_steps_},
      {"ft_max_N", st_.k_t * st_.d_max_rel * 2.0 * radius_},  // (Ft)max = k_t d_max at Rp
      {"equivalent_stiffness_N_per_m", stiffness_eq_},
  };
}

}  // namespace aggflow::modules
