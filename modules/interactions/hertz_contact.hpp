#pragma once
// Hertz (1882) elastic contact of two equal spheres: a purely repulsive law that acts only while the
// spheres overlap (docs/interactions.md, "Hertz contact"). With it a run has no cohesive well; the
// stability bound uses the contact compressed by the flow's force scale (docs/integrators.md).

#include "aggflow/components.hpp"
#include "aggflow/pair_kernel.hpp"

#include <cmath>

namespace aggflow::modules {

namespace hertz {
/// F = (4/3) E* sqrt(R*) delta^(3/2), delta = 2R - r the overlap, with E* = E / (2 (1 - nu^2)) and
/// R* = R/2 for two equal spheres of the same material (Johnson 1985, eq. 4.22); N, on j along n_ij.
inline double force(double e_star, double R, double r) {
  const double delta = 2.0 * R - r;
  return delta > 0.0 ? (4.0 / 3.0) * e_star * std::sqrt(0.5 * R) * delta * std::sqrt(delta) : 0.0;
}
}  // namespace hertz

class HertzContact final : public InteractionModel {
 public:
  static void declare(ParamDecl& d);
  HertzContact(const Params& p, const Scene& s);
  double cutoff_gap(double, double) const override { return 0.0; }
  double normal_force(double r, double ri, double rj) const override;
  void setup(const Scene& s, const ParticleState& st) override;
  void add_forces(const ParticleState& s, const PairView& pairs, ForceAccumulator& acc, const Clock& c) const override;
  void summary(nlohmann::json& j) const override;
  double effective_modulus() const { return e_star_; }

 private:
  double e_star_;
  std::string block_;
};

}  // namespace aggflow::modules
