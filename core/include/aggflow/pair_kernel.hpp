#pragma once
// Shared helpers of the built-in pair interactions: the templated central-force pair loop (one
// virtual call per step, the per-pair work is inlined; design.md "LAMMPS styles") and the
// equal-radius check of the laws that are written for equal spheres (docs/interactions.md).

#include "aggflow/components.hpp"
#include "aggflow/error.hpp"
#include "aggflow/pair_geometry.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace aggflow {

/// Relative tolerance within which two radii count as equal.
inline constexpr double kEqualRadiusTol = 1e-9;

inline bool equal_radii(double ri, double rj) {
  return std::abs(ri - rj) <= kEqualRadiusTol * std::max(std::abs(ri), std::abs(rj));
}

/// Throws a ConfigError naming the first particle whose radius differs from particle 0's.
inline void require_equal_radii(const ParticleState& s, const std::string& model, const std::string& block) {
  for (std::size_t k = 1; k < s.size(); ++k)
    if (!equal_radii(s.radius[k], s.radius[0]))
      throw ConfigError(block.empty() ? std::string("interactions") : block,
                        fmt::format("{}: particles of unequal radius are not supported (particle 0: {:g} m, "
                                    "particle {}: {:g} m); this law is the equal-sphere form, see "
                                    "docs/interactions.md",
                                    model, s.radius[0], k, s.radius[k]));
}

/// Same check for one pair (analysis calls such as normal_force).
inline void require_equal_pair(double ri, double rj, const std::string& model) {
  if (!equal_radii(ri, rj))
    throw Error(fmt::format("{}: unequal radii {:g} m and {:g} m are not supported (equal-sphere form, "
                            "docs/interactions.md)",
                            model, ri, rj));
}

/// Central pair forces: for every pair with surface gap below `cutoff_rel * R`,
/// `law_over_r(r, R, inv_R)` returns F/r, F the normal force on j along n_ij (positive: repulsive);
/// j gets +F n, i gets -F n (Newton's third law exactly, so the pair adds no net force and, being
/// central, no net torque). Pairs far beyond the cut-off are rejected on the squared distance (no
/// square root); the exact test on r decides for the others (pair_geometry.hpp). 1/R is kept for
/// the current radius (one division per radius, not per pair: all radii are equal in the laws that
/// use this kernel). The law returns F/r so that it can fold the 1/r into its own division.
template <class LawOverR>
inline void add_central_pair_forces(const ParticleState& s, const std::vector<Pair>& pairs, ForceAccumulator& acc,
                                    double cutoff_rel, LawOverR&& law_over_r) {
  const Eigen::Vector3d* x = s.x.data();
  const double* radius = s.radius.data();
  Eigen::Vector3d* gamma = acc.gamma.data();
  double R_cached = 0.0, inv_R = 0.0, reach = 0.0;
  for (const Pair& p : pairs) {
    const double R = radius[p.i];
    if (R != R_cached) R_cached = R, inv_R = 1.0 / R, reach = (2.0 + cutoff_rel) * R;
    const Eigen::Vector3d d = x[p.j] - x[p.i];
    const double r2 = d.squaredNorm();
    if (pair::surely_beyond(r2, reach)) continue;
    const double r = std::sqrt(r2);
    if (r - 2.0 * R > cutoff_rel * R) continue;
    const Eigen::Vector3d f = law_over_r(r, R, inv_R) * d;
    gamma[p.j] += f;
    gamma[p.i] -= f;
  }
}

}  // namespace aggflow
