#pragma once
// The regularized delta function of Roma, Peskin & Berger (1999), 3-point support
// (docs/ibm.md): r = |x| / dx,
//   phi(r) = (1 + sqrt(1 - 3 r^2)) / 3                 for r <= 1/2,
//   phi(r) = (5 - 3 r - sqrt(1 - 3 (1 - r)^2)) / 6     for 1/2 < r <= 3/2,
//   phi(r) = 0                                          beyond,
// delta(x) = phi(x) phi(y) phi(z) / dx^3. Everything here is in lattice units (dx = 1).
// Moments: sum_j phi(j - s) = 1 and sum_j (j - s) phi(j - s) = 0 for every shift s.

#include <cmath>

namespace aggflow::lbm::ibm {

inline double roma_phi(double r) {
  r = std::abs(r);
  if (r <= 0.5) return (1.0 + std::sqrt(1.0 - 3.0 * r * r)) / 3.0;
  if (r <= 1.5) {
    const double a = 1.0 - r;
    const double d = 1.0 - 3.0 * a * a;
    return (5.0 - 3.0 * r - std::sqrt(d > 0.0 ? d : 0.0)) / 6.0;
  }
  return 0.0;
}

/// The three nodes of the stencil along one axis around lattice coordinate xi (node k at k, the
/// lattice coordinate of a node is its index): first node and the three weights.
struct Stencil1D {
  int first = 0;
  double w[3] = {0, 0, 0};
};

inline Stencil1D roma_stencil(double xi) {
  Stencil1D s;
  const int c = static_cast<int>(std::lround(xi));
  s.first = c - 1;
  for (int k = 0; k < 3; ++k) s.w[k] = roma_phi(static_cast<double>(s.first + k) - xi);
  return s;
}

}  // namespace aggflow::lbm::ibm
