#include "modules/flow/lbm/slab_partition.hpp"

#include "aggflow/error.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace aggflow::lbm {

std::vector<int> equal_slabs(int ny, int k) {
  std::vector<int> n(static_cast<std::size_t>(k));
  for (int r = 0; r < k; ++r) n[r] = ny / k + (r < ny % k ? 1 : 0);
  return n;
}

namespace {

/// Fill ranks in order, each up to `cap`, keeping a row for every rank after it; the rows per rank, or
/// empty when the rows do not fit k ranks of that cap.
std::vector<int> fill(const std::vector<double>& w, int k, double cap) {
  const int ny = static_cast<int>(w.size());
  std::vector<int> n;
  int y = 0;
  for (int r = 0; r < k; ++r) {
    const int last_row_for_me = ny - (k - r - 1);  // rows y .. last_row_for_me - 1 may be mine
    double sum = 0.0;
    int take = 0;
    while (y + take < last_row_for_me && (take == 0 || sum + w[y + take] <= cap)) sum += w[y + take++];
    if (r == k - 1 && y + take < ny) return {};
    if (sum > cap) return {};
    n.push_back(take);
    y += take;
  }
  return y == ny ? n : std::vector<int>{};
}

}  // namespace

std::vector<int> balanced_slabs(const std::vector<double>& work, int k) {
  const int ny = static_cast<int>(work.size());
  if (k < 1 || k > ny) throw Error("balanced_slabs: each of the ranks needs at least one row");
  for (double v : work)
    if (!(v >= 0.0) || !std::isfinite(v)) throw Error("balanced_slabs: the work of a row is a finite number >= 0");
  double lo = *std::max_element(work.begin(), work.end());
  double hi = std::accumulate(work.begin(), work.end(), 0.0);
  if (!fill(work, k, lo).empty()) return fill(work, k, lo);
  // fill(cap) succeeds for every cap >= the optimum: bisect until the bracket is one part in 1e12.
  for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (fill(work, k, mid).empty() ? lo : hi) = mid;
  }
  std::vector<int> n = fill(work, k, hi);
  if (n.empty()) throw Error("balanced_slabs: no split found");  // cannot happen: fill(sum) always fits
  return n;
}

}  // namespace aggflow::lbm
