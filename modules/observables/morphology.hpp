#pragma once
// Morphology of an aggregate of spheres: radius of gyration, the Gmachowski (2002) structure
// factor S(Df), the fractal dimension from N and Rg by a bracketed root find, and the bond graph
// with its clusters. Equations: docs/aggregates.md (derivation and choices).
//
// Plain functions over plain arrays so that generators, observables and outputs share them.

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace aggflow::morphology {

/// Radius of gyration of the centres: Rg^2 = (1/N) sum |x_i - x_c|^2, x_c the mean centre
/// (docs/aggregates.md "Radius of gyration"). 0 for N <= 1.
double radius_of_gyration(const std::vector<Eigen::Vector3d>& x);

/// Structure factor of Gmachowski (2002), docs/aggregates.md eq. (2):
///   S(Df) = [ sqrt(1.56 - (1.728 - Df/2)^2) - 0.228 ]^Df * ((2 + Df)/Df)^(Df/2).
/// Defined (positive) for Df in (kDfMin, kDfDomainMax); NaN outside.
double structure_factor(double df);

/// Physical bracket of the root find: Df in [1, 3].
inline constexpr double kDfLow = 1.0;
inline constexpr double kDfHigh = 3.0;

/// Outcome of solving N = S(Df) (Rg/Rp)^Df for Df.
struct DfSolution {
  enum class Status {
    Root,        ///< a root in [lo, hi] was found; `df` is it
    TooCompact,  ///< N > S(hi) (Rg/Rp)^hi: denser than Df = hi allows; `df` = hi (clamped)
    TooSparse,   ///< N < S(lo) (Rg/Rp)^lo: more open than Df = lo allows; `df` = lo (clamped)
    Invalid      ///< N < 2 or Rg <= 0 or non-finite input; `df` = NaN
  };
  Status status = Status::Invalid;
  double df = 0.0;       ///< the root, or the clamped bound (see status), or NaN
  int iterations = 0;
  std::string message;   ///< empty for Root; otherwise why there is no root, with the numbers
  bool ok() const { return status == Status::Root; }
  /// The root, or NaN when there is none.
  double value_or_nan() const;
};

/// Solve N = S(Df) (Rg/Rp)^Df for Df in [lo, hi] (docs/aggregates.md eq. (3)). The residual is
/// taken in log form, g(Df) = ln S(Df) + Df ln(Rg/Rp) - ln N, which is increasing in Df for
/// Rg > Rp; Brent's method on the bracket, to |dDf| <= 1e-12.
DfSolution solve_fractal_dimension(double n, double rg_over_rp, double lo = kDfLow, double hi = kDfHigh);

/// Inverse: Rg/Rp for given N and Df (docs/aggregates.md eq. (1) solved for Rg).
double rg_over_rp(double n, double df);

/// Convenience: Df of the aggregate of centres `x` with primary radius `rp` (NaN when no root).
double fractal_dimension(const std::vector<Eigen::Vector3d>& x, double rp);

/// Pairs (i < j) whose surface gap |x_j - x_i| - r_i - r_j is below `bond_gap` (m).
/// O(N^2) below a few hundred particles, a cell list above.
std::vector<std::pair<std::uint32_t, std::uint32_t>> bonds(const std::vector<Eigen::Vector3d>& x,
                                                           const std::vector<double>& r, double bond_gap);

/// Connected components of the bond graph (union-find). Returns the cluster label of each
/// particle, labels 0..n_clusters-1 in order of first appearance.
std::vector<int> clusters(std::size_t n, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& bonds,
                          int* n_clusters = nullptr);

/// Number of clusters of the bond graph of `x` at cut-off `bond_gap`.
int count_clusters(const std::vector<Eigen::Vector3d>& x, const std::vector<double>& r, double bond_gap);

/// Trapezoidal time average of `y(t)` over the window [t_end - window, t_end], t_end = t.back(),
/// with linear interpolation at the window start. Requires t increasing and t.back() - t.front()
/// >= window (else NaN). docs/aggregates.md eq. (4).
double window_average(const std::vector<double>& t, const std::vector<double>& y, double window);

}  // namespace aggflow::morphology
