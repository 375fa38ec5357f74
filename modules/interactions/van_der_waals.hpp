#pragma once
// Van der Waals attraction, near-contact Hamaker form for two equal spheres (docs/interactions.md,
// docs/interactions.md §1).

#include "aggflow/components.hpp"
#include "aggflow/params.hpp"
#include "aggflow/central_law.hpp"

#include <spdlog/logger.h>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <string>

namespace aggflow::modules {

namespace vdw {
/// Near-contact limit of Hamaker (1937) for equal spheres, h = s - 2 = gap/Rp:
/// V(s) = -A_H / (12 (s - 2))   (docs/interactions.md eq. 1), J.
inline double energy(double hamaker, double h) { return -hamaker / (12.0 * h); }
/// F = -(1/Rp) dV/ds = -A_H / (12 Rp h^2), the force on j along n_ij, positive repulsive
/// (docs/interactions.md eq. 2), N.
inline double force(double hamaker, double R, double h) { return -hamaker / (12.0 * R * h * h); }
}  // namespace vdw

class VanDerWaals final : public CentralLaw<VanDerWaals> {
 public:
  static void declare(ParamDecl& d);
  VanDerWaals(const Params& p, const Scene& s);
  void summary(nlohmann::json& j) const override;

  /// The force law with the overlap guard applied.
  double law(double r, double R) const {
    const double h = std::max((r - 2.0 * R) / R, min_gap_rel_);
    return vdw::force(hamaker_, R, h);
  }
  /// law(r, R) / r with 1/R given, in one division (the per-step loop).
  double law_over_r(double r, double R, double inv_R) const {
    const double h = std::max((r - 2.0 * R) * inv_R, min_gap_rel_);
    return -hamaker_ / (12.0 * R * h * h * r);
  }
};

}  // namespace aggflow::modules
