#include "modules/interactions/hertz_contact.hpp"

namespace aggflow::modules {

void HertzContact::declare(ParamDecl& d) {
  d.real("youngs_modulus_Pa", 1.0e9, "Pa", "Young's modulus E of the particles' material").positive();
  d.real("poisson_ratio", 0.3, "1", "Poisson's ratio nu of the particles' material").min(-1.0, true).max(0.5, true);
}

HertzContact::HertzContact(const Params& p, const Scene&)
    : e_star_(p.real("youngs_modulus_Pa") / (2.0 * (1.0 - p.real("poisson_ratio") * p.real("poisson_ratio")))),
      block_(p.block.empty() ? std::string("interactions") : p.block) {}

double HertzContact::normal_force(double r, double ri, double rj) const {
  require_equal_pair(ri, rj, "hertz_contact");
  return hertz::force(e_star_, ri, r);
}

void HertzContact::setup(const Scene&, const ParticleState& s) { require_equal_radii(s, "hertz_contact", block_); }

void HertzContact::add_forces(const ParticleState& s, const PairView& pv, ForceAccumulator& acc, const Clock&) const {
  add_central_pair_forces(s, pv.pairs, acc, 0.0, [&](double r, double R, double) { return hertz::force(e_star_, R, r) / r; });
}

void HertzContact::summary(nlohmann::json& j) const { j["hertz_contact"] = {{"effective_modulus_Pa", e_star_}}; }

}  // namespace aggflow::modules
