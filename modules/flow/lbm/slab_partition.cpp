#include "modules/flow/lbm/slab_partition.hpp"

#include "aggflow/error.hpp"

#include <cmath>

namespace aggflow::lbm {

std::vector<int> equal_slabs(int ny, int k) {
  std::vector<int> n(static_cast<std::size_t>(k));
  for (int r = 0; r < k; ++r) n[r] = ny / k + (r < ny % k ? 1 : 0);
  return n;
}

namespace {

double checked(double c) {
  if (!(c >= 0.0) || !std::isfinite(c)) throw Error("balanced_slabs: the cost of a slab is a finite number >= 0");
  return c;
}

/// Fill ranks in order, each as far as `cap` allows, keeping a row for every rank after it; the rows
/// per rank, or empty when the rows do not fit k slabs of that cap.
std::vector<int> fill(int ny, int k, const SlabCost& cost, double cap) {
  std::vector<int> n;
  int y = 0;
  for (int r = 0; r < k; ++r) {
    const int end_max = ny - (k - r - 1);  // rows y .. end_max - 1 may be this rank's
    int end = y + 1;
    if (checked(cost(y, end)) > cap) return {};
    while (end < end_max && checked(cost(y, end + 1)) <= cap) ++end;
    if (r == k - 1 && end < ny) return {};
    n.push_back(end - y);
    y = end;
  }
  return n;
}

std::vector<double> prefix_sums(const std::vector<double>& work) {
  std::vector<double> p(work.size() + 1, 0.0);
  for (std::size_t y = 0; y < work.size(); ++y) p[y + 1] = p[y] + checked(work[y]);
  return p;
}

}  // namespace

std::vector<int> balanced_slabs(int ny, int k, const SlabCost& cost) {
  if (k < 1 || k > ny) throw Error("balanced_slabs: each of the ranks needs at least one row");
  double lo = 0.0;
  for (int y = 0; y < ny; ++y) lo = std::max(lo, checked(cost(y, y + 1)));
  double hi = checked(cost(0, ny));
  if (std::vector<int> n = fill(ny, k, cost, lo); !n.empty()) return n;
  for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (fill(ny, k, cost, mid).empty() ? lo : hi) = mid;
  }
  std::vector<int> n = fill(ny, k, cost, hi);
  if (n.empty()) throw Error("balanced_slabs: no split found");  // cannot happen: fill(cost(0, ny)) fits
  return n;
}

std::vector<int> balanced_slabs(const std::vector<double>& work, int k) {
  const std::vector<double> p = prefix_sums(work);
  return balanced_slabs(static_cast<int>(work.size()), k, [&p](int b, int e) { return p[e] - p[b]; });
}

}  // namespace aggflow::lbm
