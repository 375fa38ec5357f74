// Cost of one RPY mobility product against N (studies/benchmarks/rpy.md).
//
//   bench_rpy [--sizes 50,200,1000,2000,10000] [--threads 1,2] [--seconds S]
//
// Each size is a tunable_fractal-like cloud: random spheres of radius 1 in a ball whose radius
// grows as N^(1/2.3), none closer than 2 radii apart (the product's vector path; the rare overlapping
// pairs of a real aggregate take the general path row by row). For every vector level this CPU has
// and every thread count: the best wall time of one product (U = M (F, T) with the strain
// disturbance) over repeats that fill S seconds, the time per ordered pair, the speed-up over the
// same level on one thread and over the generic level, and the largest difference from the generic
// level relative to the largest velocity. Prints a markdown table.
#include "modules/flow/rpy/rpy_tensor.hpp"
#include "modules/simd/cpu_level.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace aggflow::modules;

namespace {
std::vector<long> parse_list(const char* s) {
  std::vector<long> v;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');) v.push_back(std::stol(t));
  return v;
}

std::vector<Eigen::Vector3d> cloud(std::size_t n, std::mt19937& g) {
  const double radius = 2.0 * std::pow(static_cast<double>(n), 1.0 / 2.3) + 2.0;
  std::uniform_real_distribution<double> u(-radius, radius);
  std::vector<Eigen::Vector3d> x;
  while (x.size() < n) {
    const Eigen::Vector3d p(u(g), u(g), u(g));
    if (p.norm() > radius) continue;
    bool clear = true;
    for (const auto& q : x)
      if ((p - q).squaredNorm() < 4.0) { clear = false; break; }
    if (clear) x.push_back(p);
  }
  return x;
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<long> sizes = {50, 200, 1000, 2000, 10000}, threads = {1, 2};
  double seconds = 1.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--sizes")) sizes = parse_list(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) threads = parse_list(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--seconds")) seconds = std::stod(argv[i + 1]);
    else { fmt::print(stderr, "unknown option {}\n", argv[i]); return 2; }
  }
  const simd::Level top = simd::cpu_level("RPY");
  fmt::print("| N | level | threads | best wall (ms) | ns per ordered pair | over 1 thread | over generic, same threads "
             "| largest difference from generic |\n|---|---|---|---|---|---|---|---|\n");
  std::mt19937 g(7);
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  E(0, 2) = E(2, 0) = 0.5;
  std::vector<double> generic;  // per thread count: the generic level's time at this N
  for (long nl : sizes) {
    const auto n = static_cast<std::size_t>(nl);
    const auto x = cloud(n, g);
    std::normal_distribution<double> nd;
    std::vector<Eigen::Vector3d> F(n), T(n);
    for (std::size_t i = 0; i < n; ++i) F[i] = {nd(g), nd(g), nd(g)}, T[i] = {nd(g), nd(g), nd(g)};
    std::vector<Eigen::Vector3d> U0, W0;
    generic.assign(threads.size(), 0.0);
    for (int l = 0; l <= static_cast<int>(top); ++l) {
      double one_thread = 0.0;
      for (std::size_t ti = 0; ti < threads.size(); ++ti) {
        const long th = threads[ti];
        rpy::ProductOptions opt;
        opt.level = static_cast<simd::Level>(l), opt.threads = static_cast<int>(th), opt.threads_from = 0;
        std::vector<Eigen::Vector3d> U(n), W(n);
        double best = 1e300, spent = 0.0;
        int reps = 0;
        while (spent < seconds || reps < 3) {
          std::fill(U.begin(), U.end(), Eigen::Vector3d::Zero());
          std::fill(W.begin(), W.end(), Eigen::Vector3d::Zero());
          const auto t0 = std::chrono::steady_clock::now();
          rpy::apply_mobility(x, 1.0, 1.0, F, T, U, W, &E, opt);
          const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          best = std::min(best, dt), spent += dt, ++reps;
        }
        if (U0.empty()) U0 = U, W0 = W;
        double umax = 0.0, diff = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
          umax = std::max({umax, U0[i].norm(), W0[i].norm()});
          diff = std::max({diff, (U[i] - U0[i]).norm(), (W[i] - W0[i]).norm()});
        }
        if (ti == 0) one_thread = best;
        if (l == 0) generic[ti] = best;
        fmt::print("| {} | {} | {} | {:.4g} | {:.3g} | {:.2f} | {:.2f} | {:.1e} |\n", n,
                   simd::name(static_cast<simd::Level>(l)), th, best * 1e3,
                   best * 1e9 / (static_cast<double>(n) * static_cast<double>(n - 1)), one_thread / best,
                   generic[ti] / best, diff / umax);
      }
    }
  }
}
