// bench_lbm: MLUPS of the D3Q19 lattice sweep next to a memory-bandwidth bound measured in the same
// run (studies/benchmarks/lbm.md).
//
//   bench_lbm [--sizes 64,128,200] [--threads 1,2] [--precision double,single,half] [--collision eggels_somers]
//             [--streaming two_lattice,aa] [--reps 3] [--min-time 0.5] [--copy19] [--json FILE]
//
// The scheme `aa_packed` runs the in-place sweep with its population arrays unpadded
// (SolverSpec::pad_populations off): what the padding gains. Two lattices are never padded.
//
// Bound: B_copy / (2 * 19 * sizeof(T)), B_copy the best STREAM-like copy rate (a[i] = b[i], counted
// as 2 * 8 bytes per element, the STREAM convention) with the same thread count, and 2 * 19 values
// read and written per cell update. The compiler turns that copy into memcpy, which streams its
// stores past the cache (non-temporal) for large arrays; the two-lattice sweep's ordinary stores
// first read each line they write (write-allocate), which costs a third more traffic, and the
// in-place sweep writes the lines it has just read. So a second bound is printed, from STREAM's Scale
// kernel (a[i] = q b[i], ordinary stores, same 16-byte convention). The production solver (moving
// walls) is timed with each streaming scheme of --streaming; the schemes' repetitions alternate
// (A B A B ...) so that a load from other processes falls on both, and the median of each is printed
// with the ratio to the first scheme.
#include "modules/flow/lbm/solver.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

using namespace aggflow::lbm;
using Clock = std::chrono::steady_clock;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string t;
  while (std::getline(ss, t, ',')) out.push_back(t);
  return out;
}

/// Best copy (or, with `scale`, STREAM Scale: ordinary stores) bandwidth, bytes/s in the STREAM
/// convention (16 bytes per double element), with `threads`.
double copy_bandwidth(int threads, std::size_t n, bool scale = false) {
  volatile double q_runtime = 3.0;  // a factor the compiler cannot fold: keeps Scale a real loop
  const double q = q_runtime;
  AlignedArray<double> a(n), b(n);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long long i = 0; i < static_cast<long long>(n); ++i) a[i] = 1.0, b[i] = 0.0;
  double best = 1e300;
  for (int rep = 0; rep < 6; ++rep) {
    auto t0 = Clock::now();
    double* __restrict pa = a.data();
    double* __restrict pb = b.data();
    if (scale) {
#pragma omp parallel for num_threads(threads) schedule(static)
      for (long long i = 0; i < static_cast<long long>(n); ++i) pb[i] = q * pa[i];
    } else {
#pragma omp parallel for num_threads(threads) schedule(static)
      for (long long i = 0; i < static_cast<long long>(n); ++i) pb[i] = pa[i];
    }
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return 16.0 * static_cast<double>(n) / best;
}

/// The sweep's memory access without its arithmetic (`--copy19`): 19 arrays of m doubles, `stride`
/// apart, copied into 19 others in one loop (38 concurrent streams, as in a cell update); bytes/s in
/// the copy's convention (16 per element). With a stride that is a multiple of 4 KiB the 38 streams
/// alias in the caches; padded, they do not (studies/benchmarks/lbm.md, "The copy bound").
double streams19_bandwidth(int threads, std::size_t m, std::size_t stride) {
  AlignedArray<double> a(19 * stride), b(19 * stride);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long long j = 0; j < static_cast<long long>(m); ++j)
    for (std::size_t i = 0; i < 19; ++i) a[i * stride + j] = 1.0, b[i * stride + j] = 0.0;
  double best = 1e300;
  for (int rep = 0; rep < 6; ++rep) {
    auto t0 = Clock::now();
    const double* __restrict pa = a.data();
    double* __restrict pb = b.data();
#pragma omp parallel for num_threads(threads) schedule(static)
    for (long long j = 0; j < static_cast<long long>(m); ++j) {
      #pragma GCC unroll 19
      for (std::size_t i = 0; i < 19; ++i) pb[i * stride + j] = pa[i * stride + j];
    }
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return 16.0 * 19.0 * static_cast<double>(m) / best;
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec + 1e-6 * u.ru_stime.tv_usec;
}

/// CPU share of the last timing (CPU seconds / (wall seconds * threads)): below 1 when other processes
/// shared the cores.
double g_cpu_share = 1.0;

template <class F>
double time_steps(F&& step, long long cells, double min_time, int& steps_done, int threads) {
  step();  // warm-up (first touch, caches)
  step();
  int steps = 0;
  const double c0 = cpu_seconds();
  auto t0 = Clock::now();
  double el = 0;
  do {
    step();
    ++steps;
    el = std::chrono::duration<double>(Clock::now() - t0).count();
  } while (el < min_time || steps < 2 || steps % 2);
  steps_done = steps;
  g_cpu_share = (cpu_seconds() - c0) / (el * threads);
  return static_cast<double>(cells) * steps / el * 1e-6;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> sizes{"64", "128", "200"}, threads{"1", "2"}, precs{"double", "single"},
      schemes{"two_lattice", "aa"};
  std::string collision = "eggels_somers", json_out;
  double min_time = 0.5;
  int reps = 3;
  bool copy19 = false;
  for (int a = 1; a < argc; ++a) {
    std::string k = argv[a];
    auto next = [&]() -> std::string {
      if (a + 1 >= argc) {
        fmt::print(stderr, "bench_lbm: {} needs a value\n", k);
        std::exit(2);
      }
      return argv[++a];
    };
    if (k == "--sizes") sizes = split(next());
    else if (k == "--threads") threads = split(next());
    else if (k == "--precision") precs = split(next());
    else if (k == "--collision") collision = next();
    else if (k == "--streaming") schemes = split(next());
    else if (k == "--reps") reps = std::max(1, std::stoi(next()));
    else if (k == "--min-time") min_time = std::stod(next());
    else if (k == "--copy19") copy19 = true;
    else if (k == "--json") json_out = next();
    else {
      fmt::print(stderr,
                 "usage: bench_lbm [--sizes 64,128,200] [--threads 1,2] [--precision double,single,half] [--collision "
                 "eggels_somers|bgk|trt] [--streaming two_lattice,aa,aa_packed] [--reps N] [--min-time S] [--copy19] [--json FILE]\n");
      return k == "--help" || k == "-h" ? 0 : 2;
    }
  }
  auto T0 = Clock::now();
  nlohmann::json out = nlohmann::json::array();
  fmt::print("D3Q19 {} sweep; bound = copy bandwidth / (2 * 19 * sizeof(T)); OpenMP max threads {}\n", collision,
             omp_get_max_threads());
  std::vector<double> bw, bw_scale;
  for (auto& t : threads) {
    bw.push_back(copy_bandwidth(std::stoi(t), std::size_t(1) << 26));  // 2 x 512 MiB
    bw_scale.push_back(copy_bandwidth(std::stoi(t), std::size_t(1) << 26, true));
    fmt::print("copy bandwidth, {} thread(s): {:.2f} GB/s; Scale (ordinary stores): {:.2f} GB/s\n", t, bw.back() * 1e-9,
               bw_scale.back() * 1e-9);
    if (copy19) {
      const std::size_t m = std::size_t(1) << 22;  // 19 x 32 MiB per side: a stride of 8 x 4 KiB lines
      const double plain = streams19_bandwidth(std::stoi(t), m, m), padded = streams19_bandwidth(std::stoi(t), m, m + 72);
      fmt::print("  19 arrays into 19 at once: {:.2f} GB/s ({:.0f} % of the copy) with a 4 KiB-multiple stride, {:.2f} GB/s "
                 "({:.0f} %) padded by 576 B\n", plain * 1e-9, 100 * plain / bw.back(), padded * 1e-9, 100 * padded / bw.back());
    }
  }
  fmt::print("\n{} repetitions per scheme, alternating; medians\n", reps);
  fmt::print("{:>5} {:>7} {:>9} {:>11} {:>8} {:>8} {:>8} {:>8} {:>9} {:>6} {:>7} {:>9}\n", "size", "threads", "precision",
             "scheme", "MLUPS", "bound", "% bound", "% Scale", "GB/s eff", "cpu%", "ratio", "MLUPS/cpu");
  fmt::print("(cpu%: CPU time / (wall time x threads) of the timed steps; below 100 % other processes shared the cores;\n"
             " ratio: MLUPS / MLUPS of the first scheme; MLUPS/cpu: lattice updates per CPU-second of one thread)\n");
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
  };
  for (auto& s : sizes) {
    const int n = std::stoi(s);
    for (std::size_t ti = 0; ti < threads.size(); ++ti) {
      const int th = std::stoi(threads[ti]);
      for (auto& p : precs) {
        std::vector<std::unique_ptr<LatticeSolver>> solvers;
        for (auto& sc : schemes) {
          SolverSpec sp;
          sp.grid = {n, n, n};
          sp.collision = collision;
          sp.precision = parse_precision(p);
          sp.pad_populations = sc != "aa_packed";
          sp.streaming = parse_streaming(sc == "aa_packed" ? "aa" : sc);
          sp.relax.omega = 1.0 / 0.8;
          sp.relax.omega_minus = trt_omega_minus(sp.relax.omega, 0.1875);
          sp.boundary.kind = "walls";
          sp.boundary.wall_top = {1e-3, 0, 0};
          sp.boundary.wall_bottom = {-1e-3, 0, 0};
          sp.threads = th;
          solvers.push_back(make_solver(sp));
          solvers.back()->initialize([](int, int, int) { return NodeState{}; });
        }
        const long long cells = static_cast<long long>(n) * n * n;
        std::vector<std::vector<double>> mlups(schemes.size()), share(schemes.size()), per_cpu(schemes.size());
        std::vector<int> steps(schemes.size(), 0);
        for (int r = 0; r < reps; ++r)
          for (std::size_t k = 0; k < schemes.size(); ++k) {
            mlups[k].push_back(time_steps([&] { solvers[k]->step(); }, cells, min_time, steps[k], th));
            share[k].push_back(g_cpu_share);
            per_cpu[k].push_back(mlups[k].back() / (g_cpu_share * th));
          }
        const double bytes = 2.0 * kQ * (p == "double" ? 8 : p == "half" ? 2 : 4);
        const double bound = bw[ti] / bytes * 1e-6;
        const double bound_scale = bw_scale[ti] / bytes * 1e-6;
        const double base = median(mlups[0]);
        for (std::size_t k = 0; k < schemes.size(); ++k) {
          const double m = median(mlups[k]), cs = median(share[k]), mc = median(per_cpu[k]);
          fmt::print("{:>5} {:>7} {:>9} {:>11} {:>8.1f} {:>8.1f} {:>7.0f}% {:>7.0f}% {:>9.2f} {:>5.0f}% {:>7.2f} {:>9.1f}\n", n,
                     th, p, schemes[k], m, bound, 100 * m / bound, 100 * m / bound_scale, m * bytes * 1e-3, 100 * cs,
                     m / base, mc);
          out.push_back({{"size", n}, {"threads", th}, {"precision", p}, {"scheme", schemes[k]}, {"mlups", m},
                         {"mlups_reps", mlups[k]}, {"ratio", m / base}, {"mlups_per_cpu_s", mc}, {"bound_mlups", bound},
                         {"bound_scale_mlups", bound_scale}, {"copy_GB_s", bw[ti] * 1e-9},
                         {"scale_GB_s", bw_scale[ti] * 1e-9}, {"steps", steps[k]}, {"cpu_share", cs},
                         {"memory_bytes", solvers[k]->bytes()}});
        }
      }
    }
  }
  fmt::print("\ntotal bench time {:.1f} s\n", std::chrono::duration<double>(Clock::now() - T0).count());
  if (!json_out.empty()) std::ofstream(json_out) << out.dump(2) << '\n';
  return 0;
}
