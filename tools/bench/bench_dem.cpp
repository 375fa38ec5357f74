// Cost of one DEM step (studies/benchmarks/dem.md).
//
//   bench_dem [--source DIR] [--repeats R] [--sizes 50,200,1000,5000] [--skip-scaling] [--skip-breakdown] [--skip-loop]
//             [--skip-mobility]
//
// 1. Breakdown for the study's reference case (configs/reference.yaml, N = 50) after a warm-up of
//    20000 steps: Simulation::step() as a whole, then each component called directly on a copy of
//    the state (every interaction's add_forces, the flow, the integrator, the neighbour-list
//    update, a replica of the kernel's per-step state check, one morphology sample amortised over
//    the sampling interval).
// 2. Cost per step against N (tunable_fractal aggregates of N spheres, same physics), 1 and 2
//    OpenMP threads.
// 3. The full loop (Simulation::run, as the command line runs it) with and without tangential
//    springs and outputs, the neighbour rebuild count, the peak resident memory.
// 4. One flow mobility call (free_draining against rpy) on the reference aggregate.
//
// Each timing is the process CPU time per step, minimum and median over R repeats, and the best
// wall-clock time (on a shared machine the wall clock also counts the waits for a core; with 2
// threads CPU time adds both threads, so compare wall times there).
#include "aggflow/config.hpp"
#include "aggflow/registry.hpp"
#include "aggflow/simulation.hpp"
#include "modules/integrators/semi_implicit.hpp"
#include "modules/builtin.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace aggflow;
namespace fs = std::filesystem;

namespace {

std::shared_ptr<spdlog::logger> quiet() {
  static auto log = std::make_shared<spdlog::logger>("bench", std::make_shared<spdlog::sinks::null_sink_mt>());
  return log;
}

Registries& registries() {
  static Registries* r = [] {
    auto* p = new Registries();
    register_builtin_components(*p);
    return p;
  }();
  return *r;
}

/// The source tree: --source DIR, else the first of the current directory and the directories
/// above the executable that holds configs/reference.yaml (build trees live inside the source tree).
std::string& source_override() {
  static std::string s;
  return s;
}
std::string source_dir() {
  if (!source_override().empty()) return source_override();
  static const std::string found = [] {
    std::error_code ec;
    if (fs::exists("configs/reference.yaml", ec)) return std::string(".");
    for (fs::path d = fs::read_symlink("/proc/self/exe", ec).parent_path(); !d.empty() && d != d.root_path();
         d = d.parent_path())
      if (fs::exists(d / "configs/reference.yaml", ec)) return d.string();
    return std::string(".");
  }();
  return found;
}

fs::path scratch(const std::string& name) {
  auto d = fs::temp_directory_path() / fmt::format("aggflow-bench-dem-{}-{}", ::getpid(), name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

struct Stat {
  double min = 0, median = 0;  ///< CPU seconds of this process per call
  double wall_min = 0;         ///< wall-clock seconds per call, best repeat
};

/// CPU time of the whole process (all threads), s. On a shared machine the wall clock also counts
/// the time the process waited for a core; the CPU time is the cost of the work itself.
double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

/// Seconds per call of `f` (called `calls` times per repeat).
Stat time_per_call(int repeats, long long calls, const std::function<void()>& f) {
  std::vector<double> t, w;
  for (int r = 0; r < repeats; ++r) {
    const double c0 = cpu_now();
    auto t0 = std::chrono::steady_clock::now();
    for (long long k = 0; k < calls; ++k) f();
    w.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / double(calls));
    t.push_back((cpu_now() - c0) / double(calls));
  }
  std::sort(t.begin(), t.end());
  std::sort(w.begin(), w.end());
  return {t.front(), t[t.size() / 2], w.front()};
}

std::string us(const Stat& s) { return fmt::format("{:.3f} | {:.3f} | {:.3f}", s.min * 1e6, s.median * 1e6, s.wall_min * 1e6); }

/// The reference case from configs/reference.yaml (or another config) with extra --set overrides.
std::unique_ptr<Simulation> reference(const std::vector<std::string>& sets, const std::string& name,
                                      const std::string& config = "configs/reference.yaml") {
  LoadOptions opt;
  opt.overrides = sets;
  RunConfig cfg = load_config(source_dir() + "/" + config, opt, registries());
  auto sim = std::make_unique<Simulation>(cfg, registries(), scratch(name), quiet());
  sim->setup();
  return sim;
}

/// The reference physics on a tunable_fractal aggregate of n spheres (no study.aggregate).
std::unique_ptr<Simulation> sized(int n, bool springs, const std::string& name) {
  std::ostringstream y;
  y << "study: {ffp_max_N: 1.0e-10, fn_ratio: 10" << (springs ? ", ft_ratio: 0.1" : "") << "}\n"
    << "aggregate: {type: tunable_fractal, n: " << n << ", seed: 1}\n"
    << "interactions:\n  - {type: van_der_waals}\n  - {type: born_repulsion}\n"
    << (springs ? "  - {type: tangential_spring}\n" : "") << "flow: {type: free_draining}\n"
    << "integrator: {type: semi_implicit}\nobservables: []\noutputs: []\n"
    << "run: {duration_strain: 1.0, dt_s: 1.0e-9, progress_interval_s: 0}\n";
  RunConfig cfg = load_config_string(y.str(), name + ".yaml", LoadOptions{}, registries());
  auto sim = std::make_unique<Simulation>(cfg, registries(), scratch(name), quiet());
  sim->setup();
  return sim;
}

template <class I>
std::unique_ptr<I> build(const Registry<I>& reg, const ComponentConfig& c, const Scene& scene) {
  return reg.find(c.type)->create(c.params, scene);
}

/// Replica of Simulation::check_state (private): finite state and no overlap, every step.
void check_state_replica(const ParticleState& s, const std::vector<Pair>& pairs, volatile int& sink) {
  int bad = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    bad += !s.x[i].allFinite() || !s.v[i].allFinite() || !s.omega[i].allFinite();
  for (const auto& p : pairs) bad += (s.x[p.j] - s.x[p.i]).norm() <= s.radius[p.i] + s.radius[p.j];
  sink = sink + bad;
}

/// The check of core/src/simulation.cpp (studies/benchmarks/dem.md, "Where the instructions go"):
/// one finiteness test of a sum (x - x is 0 for finite x, NaN otherwise) and squared distances;
/// the detailed loops run only when it fails.
void check_state_proposed(const ParticleState& s, const std::vector<Pair>& pairs, volatile int& sink) {
  double z = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) z += (s.x[i] - s.x[i]).sum() + (s.v[i] - s.v[i]).sum() + (s.omega[i] - s.omega[i]).sum();
  int bad = !(z == 0.0);
  for (const auto& p : pairs) {
    const double c = s.radius[p.i] + s.radius[p.j];
    bad += (s.x[p.j] - s.x[p.i]).squaredNorm() <= c * c;
  }
  sink = sink + bad;
}

void breakdown(int repeats) {
  auto sim = reference({"outputs=[]", "run.progress_interval_s=0"}, "breakdown");
  for (int k = 0; k < 20000; ++k) sim->step();  // a representative, relaxed state
  const long long calls = 20000;
  const Stat whole = time_per_call(repeats, calls, [&] { sim->step(); });
  const Stat forces = time_per_call(repeats, calls, [&] { sim->compute_forces(); });

  ParticleState st = sim->state();
  ContactHistory hist = sim->history();
  NeighborList nl = sim->neighbors();
  const std::vector<Pair> pairs = nl.pairs();
  ForceAccumulator acc;
  acc.reset(st.size());
  Clock clock = sim->clock();
  const Scene& scene = sim->scene();
  const RunConfig& cfg = sim->config();

  fmt::print("## Breakdown, reference case (N = {}, {} pairs in the list, {} threads)\n\n", st.size(), pairs.size(),
             omp_get_max_threads());
  fmt::print("| part | CPU min (us/step) | CPU median (us/step) | wall min (us/step) |\n|---|---|---|---|\n");
  fmt::print("| Simulation::step() (forces + integrator) | {} |\n", us(whole));
  fmt::print("| Simulation::compute_forces() | {} |\n", us(forces));
  fmt::print("| accumulator reset | {} |\n", us(time_per_call(repeats, calls, [&] { acc.reset(st.size()); })));
  fmt::print("| neighbour-list update (no rebuild) | {} |\n",
             us(time_per_call(repeats, calls, [&] { nl.update(st, hist); })));
  PairView pv{pairs, hist};
  for (std::size_t k = 0; k < sim->interactions().size(); ++k) {
    InteractionModel* m = sim->interactions()[k].get();
    fmt::print("| {} add_forces | {} |\n", cfg.interactions[k].type,
               us(time_per_call(repeats, calls, [&] { m->add_forces(st, pv, acc, clock); })));
  }
  auto flow = build(registries().flows, cfg.flow, scene);
  fmt::print("| {} add_forces | {} |\n", cfg.flow.type,
             us(time_per_call(repeats, calls, [&] { flow->add_forces(st, acc, clock); })));
  // The integrator on a copy, with the forces of the real state (the copy drifts a little; the cost
  // does not depend on it).
  sim->compute_forces();
  const ForceAccumulator real = sim->forces();
  ParticleState moving = sim->state();
  auto integ = build(registries().integrators, cfg.integrator, scene);
  if (const auto* si = dynamic_cast<const modules::SemiImplicit*>(integ.get()))
    fmt::print("| {} update | {} |\n", cfg.integrator.type,
               us(time_per_call(repeats, calls, [&] { si->step(moving, real, clock.dt); })));
  volatile int sink = 0;
  fmt::print("| state check (replica of Simulation::check_state, every step) | {} |\n",
             us(time_per_call(repeats, calls, [&] { check_state_replica(st, pairs, sink); })));
  fmt::print("| state check as proposed for core (squared distances, one finiteness sum) | {} |\n",
             us(time_per_call(repeats, calls, [&] { check_state_proposed(st, pairs, sink); })));
  const double strain_per_step = clock.dt * clock.shear_rate;
  const double sample_every = std::max(1.0, std::round(cfg.run.real("sample_interval_strain") / strain_per_step));
  for (const auto& oc : cfg.observables) {
    auto obs = build(registries().observables, oc, scene);
    obs->setup(scene, st, clock);
    const Stat one = time_per_call(repeats, 200, [&] { obs->sample(st, clock); });
    fmt::print("| {} sample, every {:.0f} steps: {:.1f} us per sample | {:.5f} | {:.5f} | {:.5f} |\n", oc.type,
               sample_every, one.min * 1e6, one.min * 1e6 / sample_every, one.median * 1e6 / sample_every,
               one.wall_min * 1e6 / sample_every);
  }
  NeighborList rebuilt = nl;
  const Stat rb = time_per_call(repeats, 2000, [&] { rebuilt.update(st, hist, true); });
  fmt::print("| neighbour-list rebuild (one, with history remap) | {} |\n\n", us(rb));
}

void scaling(int repeats, const std::vector<int>& sizes) {
  fmt::print("## Cost per step against N (Simulation::step(), tunable_fractal aggregates, reference physics)\n\n");
  fmt::print("| N | pairs | threads | CPU min (us/step) | CPU median (us/step) | wall min (us/step) | CPU min per particle (ns) |\n"
             "|---|---|---|---|---|---|---|\n");
  for (int n : sizes) {
    for (int threads : {1, 2}) {
      omp_set_num_threads(threads);
      auto sim = sized(n, true, fmt::format("n{}", n));
      for (int k = 0; k < 2000; ++k) sim->step();
      const long long calls = std::max<long long>(200, 2000000 / n);
      const Stat s = time_per_call(repeats, calls, [&] { sim->step(); });
      fmt::print("| {} | {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.1f} |\n", n, sim->neighbors().pairs().size(), threads,
                 s.min * 1e6, s.median * 1e6, s.wall_min * 1e6, s.min * 1e9 / n);
    }
  }
  omp_set_num_threads(1);
  fmt::print("\n");
}

void loop(int repeats) {
  fmt::print("## The full loop (Simulation::run, strain 0.02 = 75397 steps, 1 thread)\n\n");
  fmt::print("| variant | CPU min (us/step) | CPU median (us/step) | wall min (us/step, summary.json) | neighbour rebuilds | pairs |\n"
             "|---|---|---|---|---|---|\n");
  struct V {
    const char* name;
    std::vector<std::string> sets;
  };
  const std::vector<V> variants = {
      {"reference.yaml as shipped (morphology + h5md)", {}},
      {"outputs: []", {"outputs=[]"}},
      {"outputs: [], observables: []", {"outputs=[]", "observables=[]"}},
      {"without tangential springs (outputs: [])",
       {"outputs=[]", "interactions=[{type: van_der_waals}, {type: born_repulsion}]"}},
  };
  for (const auto& v : variants) {
    std::vector<double> t, w;
    long long rebuilds = 0, pairs = 0;
    for (int r = 0; r < repeats; ++r) {
      auto sets = v.sets;
      sets.push_back("run.duration_strain=0.02");
      sets.push_back("run.progress_interval_s=0");
      sets.push_back("run.threads=1");
      auto sim = reference(sets, "loop");  // set up here: run() only steps, samples and writes
      const double c0 = cpu_now();
      RunResult res = sim->run();
      t.push_back((cpu_now() - c0) / res.summary["steps"].get<double>());
      w.push_back(res.summary["time_per_step_s"].get<double>());
      rebuilds = res.summary["neighbors"]["rebuilds"].get<long long>();
      pairs = res.summary["neighbors"]["pairs"].get<long long>();
    }
    std::sort(t.begin(), t.end());
    std::sort(w.begin(), w.end());
    fmt::print("| {} | {:.3f} | {:.3f} | {:.3f} | {} | {} |\n", v.name, t.front() * 1e6, t[t.size() / 2] * 1e6,
               w.front() * 1e6, rebuilds, pairs);
  }
  fmt::print("\n");
}

/// One FlowModel::mobility call (velocities from the forces) of free_draining and rpy on the reference
/// aggregate (N = 50): the cost that each right-hand side of `overdamped` pays for its flow
/// (studies/benchmarks/dem.md, "rpy").
void mobility(int repeats) {
  fmt::print("\n## Flow mobility per call (velocities from forces), us\n\n");
  fmt::print("| N | free_draining (CPU min / median / wall min) | rpy | rpy, shear_disturbance: false | rpy / free_draining |\n|---|---|---|---|---|\n");
  {
    const int n = 50;
    Stat st[3];
    const char* flows[3] = {"flow.type=free_draining", "flow.type=rpy", "flow.shear_disturbance=false"};
    for (int k = 0; k < 3; ++k) {
      std::vector<std::string> sets = {"observables=[]", "outputs=[]", k == 0 ? flows[0] : flows[1]};
      if (k == 2) sets.push_back(flows[2]);
      auto sim = reference(sets, fmt::format("mobility-{}-{}", n, k), "configs/reference-overdamped.yaml");
      const ParticleState& s = sim->state();
      std::vector<Eigen::Vector3d> F(s.size()), T(s.size());
      for (std::size_t i = 0; i < s.size(); ++i) F[i] = {1e-12 * double(i % 7), -2e-12, 3e-12}, T[i] = {0, 1e-18, 0};
      Motion m;
      const long long calls = std::max<long long>(10, 200000 / (static_cast<long long>(n) * n / 50 + 1));
      st[k] = time_per_call(repeats, calls, [&] { sim->flow().mobility(s, F, T, m); });
    }
    const auto cell = [](const Stat& x) {
      return fmt::format("{:.3f} / {:.3f} / {:.3f}", x.min * 1e6, x.median * 1e6, x.wall_min * 1e6);
    };
    fmt::print("| {} | {} | {} | {} | {:.1f} |\n", n, cell(st[0]), cell(st[1]), cell(st[2]), st[1].min / st[0].min);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 5;
  bool do_breakdown = true, do_scaling = true, do_loop = true, do_mobility = true;
  std::vector<int> sizes = {50, 200, 1000, 5000};
  for (int k = 1; k < argc; ++k) {
    if (!std::strcmp(argv[k], "--repeats") && k + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++k]));
    } else if (!std::strcmp(argv[k], "--sizes") && k + 1 < argc) {
      sizes.clear();
      std::stringstream ss(argv[++k]);
      for (std::string c; std::getline(ss, c, ',');) sizes.push_back(std::stoi(c));
    } else if (!std::strcmp(argv[k], "--source") && k + 1 < argc) {
      source_override() = argv[++k];
    } else if (!std::strcmp(argv[k], "--skip-scaling")) {
      do_scaling = false;
    } else if (!std::strcmp(argv[k], "--skip-breakdown")) {
      do_breakdown = false;
    } else if (!std::strcmp(argv[k], "--skip-loop")) {
      do_loop = false;
    } else if (!std::strcmp(argv[k], "--skip-mobility")) {
      do_mobility = false;
    } else {
      std::fprintf(stderr, "usage: bench_dem [--source DIR] [--repeats R] [--sizes 50,200,...] [--skip-breakdown] [--skip-scaling] [--skip-loop] [--skip-mobility]\n");
      return 2;
    }
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // line by line, also into a file
  spdlog::set_default_logger(quiet());
  omp_set_num_threads(1);
  if (do_breakdown) breakdown(repeats);
  if (do_loop) loop(repeats);
  if (do_scaling) scaling(repeats, sizes);
  if (do_mobility) mobility(repeats);
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  fmt::print("peak resident memory of this process: {:.1f} MiB\n", double(ru.ru_maxrss) / 1024.0);
  return 0;
}
