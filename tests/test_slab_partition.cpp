// The split of a lattice's rows into slabs (docs/lbm.md, "Across machines with MPI"): balanced_slabs
// against every split by brute force on small cases, and the even split it leaves to equal_slabs.
#include "modules/flow/lbm/slab_partition.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <numeric>
#include <random>

using namespace aggflow::lbm;

namespace {

double largest_slab(const std::vector<double>& w, const std::vector<int>& n) {
  double worst = 0;
  std::size_t y = 0;
  for (int rows : n) {
    double sum = 0;
    for (int k = 0; k < rows; ++k) sum += w[y++];
    worst = std::max(worst, sum);
  }
  return worst;
}

/// The least largest slab over every split of w into k slabs of one row or more.
double best_by_brute_force(const std::vector<double>& w, std::size_t from, int k) {
  if (k == 1) return std::accumulate(w.begin() + static_cast<long>(from), w.end(), 0.0);
  double best = INFINITY, head = 0;
  for (std::size_t end = from + 1; end + static_cast<std::size_t>(k - 1) <= w.size(); ++end) {
    head += w[end - 1];
    best = std::min(best, std::max(head, best_by_brute_force(w, end, k - 1)));
  }
  return best;
}

}  // namespace

TEST_CASE("lbm: balanced slabs have the least largest work of any split, one row or more each", "[lbm]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int ny = 1 + trial % 11, k = 1 + trial % std::min(ny, 5);
    std::vector<double> w(static_cast<std::size_t>(ny));
    for (auto& v : w) v = trial % 3 == 0 ? std::floor(u(rng)) : u(rng);  // integers: ties
    if (trial % 7 == 0) w[static_cast<std::size_t>(ny / 2)] += 100.0;    // a spike: the aggregate's rows
    INFO("trial " << trial << " ny " << ny << " k " << k);
    const std::vector<int> n = balanced_slabs(w, k);
    REQUIRE(n.size() == static_cast<std::size_t>(k));
    CHECK(std::accumulate(n.begin(), n.end(), 0) == ny);
    CHECK(*std::min_element(n.begin(), n.end()) >= 1);
    const double best = best_by_brute_force(w, 0, k);
    CHECK(largest_slab(w, n) <= best * (1 + 1e-11) + 1e-300);
  }
  // the lattice's own shape: 72 rows of 100 nodes, markers on the middle 20
  std::vector<double> w(72, 100.0);
  for (int y = 26; y < 46; ++y) w[static_cast<std::size_t>(y)] += 300.0;
  const std::vector<int> n = balanced_slabs(w, 4);
  CHECK(n[0] > 18);
  CHECK(n[1] < 18);
  CHECK(n[2] < 18);
  CHECK(n[3] > 18);
  CHECK(equal_slabs(72, 4) == std::vector<int>{18, 18, 18, 18});
  CHECK(equal_slabs(10, 4) == std::vector<int>{3, 3, 2, 2});
  CHECK_THROWS(balanced_slabs({1.0, 2.0}, 3));
  CHECK_THROWS(balanced_slabs({1.0, -2.0}, 1));
}
