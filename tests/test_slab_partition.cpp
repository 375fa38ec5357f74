// The split of a lattice's rows into slabs (docs/lbm.md, "Across machines with MPI"): balanced_slabs
// against every split by brute force on small cases, with a work per row and with the immersed
// boundary's kind of cost (a marker counts once on each slab its stencil reaches), and the even split.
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

/// The same for a cost of any slab.
double best_by_brute_force(int ny, const SlabCost& cost, int from, int k) {
  if (k == 1) return cost(from, ny);
  double best = INFINITY;
  for (int end = from + 1; end + (k - 1) <= ny; ++end) best = std::min(best, std::max(cost(from, end), best_by_brute_force(ny, cost, end, k - 1)));
  return best;
}

double largest_slab(const SlabCost& cost, const std::vector<int>& n) {
  double worst = 0;
  int y = 0;
  for (int rows : n) {
    worst = std::max(worst, cost(y, y + rows));
    y += rows;
  }
  return worst;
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
  // The immersed boundary's cost: a row's nodes plus, per marker, c once on every slab its 3-row
  // stencil reaches: it grows with the slab but is no sum over rows.
  for (int trial = 0; trial < 100; ++trial) {
    const int ny = 3 + trial % 10, k = 1 + trial % std::min(ny, 4);
    std::vector<int> first(static_cast<std::size_t>(5 + trial % 20));
    std::uniform_int_distribution<int> row(0, ny - 3);
    for (auto& f : first) f = row(rng);
    const double c = 0.5 * (trial % 7);
    const SlabCost cost = [&](int b, int e) {
      double sum = 4.0 * (e - b);
      for (int f : first) sum += f + 2 >= b && f < e ? c : 0.0;
      return sum;
    };
    INFO("trial " << trial << " ny " << ny << " k " << k);
    const std::vector<int> split = balanced_slabs(ny, k, cost);
    REQUIRE(split.size() == static_cast<std::size_t>(k));
    CHECK(std::accumulate(split.begin(), split.end(), 0) == ny);
    CHECK(*std::min_element(split.begin(), split.end()) >= 1);
    CHECK(largest_slab(cost, split) <= best_by_brute_force(ny, cost, 0, k) * (1 + 1e-11));
  }
  CHECK_THROWS(balanced_slabs({1.0, 2.0}, 3));
  CHECK_THROWS(balanced_slabs({1.0, -2.0}, 1));
}
