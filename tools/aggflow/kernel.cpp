// `aggflow kernel FILE [--out DIR] [--jobs N]`: a breakage-kernel campaign (docs/breakage-kernel.md).
//
// The campaign file names a material, a fluid, a flow model, sizes N, shear rates G, a fractal
// dimension target, M realisations per (N, G) and a cap. Every run is one case of the sweep
// machinery (cases.hpp): a fresh tunable_fractal aggregate of its own seed, run inertia-free until
// it breaks or reaches the cap, into DIR/cases/<id>/; a killed campaign resumes where it stopped.
// The run config they share is written to DIR/base.yaml; DIR/campaign.json lists the cases, and at
// the end tools/breakage_kernel.py turns the summaries into DIR/kernel.csv and DIR/kernel.json.

#include "aggflow/error.hpp"
#include "aggflow/params.hpp"
#include "aggflow/run_lock.hpp"
#include "modules/generators/generators.hpp"
#include "tools/aggflow/cases.hpp"
#include "tools/aggflow/commands.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <set>

namespace aggflow {

namespace {

using batch::Case;
using batch::Record;
using batch::where;
using nlohmann::json;
namespace fs = std::filesystem;

/// |Df - target| the generator must reach at a size for the size to be accepted.
constexpr double kDfTolerance = 0.05;
/// Seeds: seed + point * kSeedStride + realisation, so that raising M keeps every finished run.
constexpr long long kSeedStride = 100000;

const std::vector<std::string> kKeys = {"description", "material", "fluid", "flow", "sizes", "shear_rates_1_s",
                                        "df_target", "realisations", "cap_strain", "cap_time_s", "seed", "jobs", "set"};

std::string g6(double v) { return fmt::format("{:.6g}", v); }

double positive_number(const fs::path& file, const YAML::Node& n, const std::string& what) {
  double v = 0.0;
  std::string why;
  if (!n || !n.IsScalar() || !parse_number(n.Scalar(), v, why) || !(v > 0.0))
    throw ConfigError(n ? where(file, n) : file.string() + ":1:1",
                      fmt::format("{} must be a positive number, got '{}'", what, n ? batch::yaml_text(n) : ""));
  return v;
}

long long integer_at_least(const fs::path& file, const YAML::Node& n, long long lo, const std::string& what) {
  double v = 0.0;
  std::string why;
  if (!n.IsScalar() || !parse_number(n.Scalar(), v, why) || v != std::floor(v) || v < static_cast<double>(lo) || v > 1e9)
    throw ConfigError(where(file, n), fmt::format("{} must be an integer >= {}, got '{}'", what, lo, batch::yaml_text(n)));
  return static_cast<long long>(v);
}

void only_keys(const fs::path& file, const YAML::Node& m, const std::vector<std::string>& keys, const std::string& block) {
  if (!m.IsMap()) throw ConfigError(where(file, m), "`" + block + ":` is a mapping of " + fmt::format("{}", fmt::join(keys, ", ")));
  for (const auto& kv : m)
    if (std::find(keys.begin(), keys.end(), kv.first.Scalar()) == keys.end())
      throw ConfigError(where(file, kv.first), fmt::format("unknown key '{}' in `{}:`; allowed: {}", kv.first.Scalar(), block,
                                                           fmt::join(keys, ", ")));
}

/// A list of shear rates G > 0, or a log-spaced range {from, to, count}.
std::vector<double> shear_rates(const fs::path& file, const YAML::Node& gs, const std::string& key) {
  std::vector<double> out;
  if (gs.IsSequence()) {
    if (gs.size() == 0) throw ConfigError(where(file, gs), fmt::format("`{}:` needs a non-empty list of shear rates G > 0 (1/s)", key));
    for (const auto& g : gs) out.push_back(positive_number(file, g, "a shear rate G (1/s)"));
  } else if (gs.IsMap()) {
    only_keys(file, gs, {"from", "to", "count"}, key);
    for (const char* k : {"from", "to", "count"})
      if (!gs[k]) throw ConfigError(where(file, gs), fmt::format("a range of shear rates needs `{}:` (from, to, count: log-spaced)", k));
    const double lo = positive_number(file, gs["from"], key + ".from (1/s)");
    const double hi = positive_number(file, gs["to"], key + ".to (1/s)");
    const long long n = integer_at_least(file, gs["count"], 2, key + ".count");
    if (!(hi > lo)) throw ConfigError(where(file, gs["to"]), key + ".to must exceed `from`");
    for (long long k = 0; k < n; ++k)
      out.push_back(lo * std::pow(hi / lo, static_cast<double>(k) / static_cast<double>(n - 1)));
  } else {
    throw ConfigError(where(file, gs), fmt::format("`{}:` is a list of shear rates or a range {{from, to, count}}", key));
  }
  return out;
}

/// M, the runs per (N, G): at least 2, at most the seeds' stride.
long long realisations(const fs::path& file, const YAML::Node& n, const std::string& key) {
  const long long m = integer_at_least(file, n, 2, fmt::format("`{}:` (M, runs per (N, G))", key));
  if (m > kSeedStride) throw ConfigError(where(file, n), fmt::format("`{}:` is at most {}", key, kSeedStride));
  return m;
}

struct Campaign {
  fs::path file;
  std::string description, flow = "free_draining";
  double fn_max = 0.0, ft_max = 0.0, rp = 1e-6, mu = 1e-3, df_target = 2.30, cap_strain = 0.0, cap_time = 0.0;
  std::vector<double> shear_rates;  ///< the campaign's G, which a size may replace
  long long realisations = 0, seed = 1;
  /// Per size: its M and its shear rates (the campaign's unless the size's entry gives its own).
  struct Size {
    long long n = 0, realisations = 0;
    std::vector<double> shear_rates;
    YAML::Node node;
  };
  std::vector<Size> per_size;
  int jobs = 0;
  std::vector<batch::Override> sets;
  std::vector<Case> cases;
  json case_list = json::array();  ///< per case: id, N, G, seed, realisation
};

/// The campaign's particle counts N, in its order.
std::vector<long long> sizes(const Campaign& c) {
  std::vector<long long> ns;
  for (const auto& s : c.per_size) ns.push_back(s.n);
  return ns;
}

/// Reads and checks the whole campaign file, including that the generator builds every size at the
/// target Df, so that nothing runs before the file is known good.
Campaign load_campaign(const fs::path& file) {
  Campaign c;
  c.file = file;
  const YAML::Node root = load_yaml_file(file.string(), "kernel campaign file");
  if (!root.IsMap()) throw ConfigError(file.string() + ":1:1", "a kernel campaign file is a mapping (docs/breakage-kernel.md)");
  only_keys(file, root, kKeys, "the kernel campaign file");
  for (const char* k : {"material", "sizes", "shear_rates_1_s", "realisations"})
    if (!root[k]) throw ConfigError(file.string() + ":1:1", fmt::format("`{}:` is required (docs/breakage-kernel.md)", k));
  if (root["description"]) c.description = batch::yaml_text(root["description"]);

  const YAML::Node mat = root["material"];
  only_keys(file, mat, {"fn_max_N", "ft_max_N", "radius_m"}, "material");
  c.fn_max = positive_number(file, mat["fn_max_N"], "material.fn_max_N ((Fn)max, the cohesive force barrier, N)");
  c.ft_max = positive_number(file, mat["ft_max_N"], "material.ft_max_N ((Ft)max = k_t d_max, N)");
  if (mat["radius_m"]) c.rp = positive_number(file, mat["radius_m"], "material.radius_m (Rp, m)");
  if (const YAML::Node fl = root["fluid"]) {
    only_keys(file, fl, {"viscosity_Pa_s"}, "fluid");
    if (fl["viscosity_Pa_s"]) c.mu = positive_number(file, fl["viscosity_Pa_s"], "fluid.viscosity_Pa_s");
  }
  if (const YAML::Node f = root["flow"]) {
    c.flow = f.IsScalar() ? f.Scalar() : "";
    if (c.flow != "free_draining" && c.flow != "rpy")
      throw ConfigError(where(file, f), "`flow:` is free_draining or rpy, got '" + batch::yaml_text(f) + "'");
  }
  if (root["df_target"]) {
    c.df_target = positive_number(file, root["df_target"], "df_target");
    if (c.df_target < 1.0 || c.df_target > 3.0)
      throw ConfigError(where(file, root["df_target"]), "df_target must lie in [1, 3], got " + g6(c.df_target));
  }
  c.shear_rates = shear_rates(file, root["shear_rates_1_s"], "shear_rates_1_s");
  c.realisations = realisations(file, root["realisations"], "realisations");
  // A size is N, or {n: N, realisations: M, shear_rates_1_s: ...} with its own M or G (larger
  // aggregates break at lower G and cost more per run).
  const YAML::Node sz = root["sizes"];
  if (!sz.IsSequence() || sz.size() == 0)
    throw ConfigError(where(file, sz), "`sizes:` needs a non-empty list of particle counts N, or of {n, realisations, "
                                       "shear_rates_1_s}");
  for (const auto& e : sz) {
    Campaign::Size s{0, c.realisations, c.shear_rates, e};
    if (e.IsMap()) {
      only_keys(file, e, {"n", "realisations", "shear_rates_1_s"}, "sizes[]");
      if (!e["n"]) throw ConfigError(where(file, e), "a size given as a mapping needs `n:` (its particle count N)");
      s.n = integer_at_least(file, e["n"], 3, "a size N");
      if (e["realisations"]) s.realisations = realisations(file, e["realisations"], "sizes[].realisations");
      if (e["shear_rates_1_s"]) s.shear_rates = shear_rates(file, e["shear_rates_1_s"], "sizes[].shear_rates_1_s");
    } else {
      s.n = integer_at_least(file, e, 3, "a size N");
    }
    c.per_size.push_back(std::move(s));
  }
  if (root["seed"]) c.seed = integer_at_least(file, root["seed"], 0, "`seed:`");
  if (root["jobs"]) c.jobs = static_cast<int>(integer_at_least(file, root["jobs"], 1, "`jobs:`"));
  if (root["cap_strain"] && root["cap_time_s"])
    throw ConfigError(where(file, root["cap_time_s"]), "give one cap: cap_strain or cap_time_s");
  if (root["cap_strain"]) c.cap_strain = positive_number(file, root["cap_strain"], "cap_strain");
  else if (root["cap_time_s"]) c.cap_time = positive_number(file, root["cap_time_s"], "cap_time_s (s)");
  else throw ConfigError(file.string() + ":1:1", "a cap is required: cap_strain (strain G t) or cap_time_s");
  c.sets = batch::parse_sets(root["set"], file);

  // Every size at the target Df: the generator's aggregate for the first seed must come within
  // kDfTolerance (small N cannot reach every Df: a triangle's Rg is fixed by its contacts).
  for (std::size_t k = 0; k < c.per_size.size(); ++k) {
    generators::FractalOptions o;
    o.n = static_cast<int>(c.per_size[k].n);
    o.df_target = c.df_target;
    o.seed = static_cast<std::uint64_t>(c.seed);
    double df = std::numeric_limits<double>::quiet_NaN();
    try {
      df = generators::tunable_fractal(o, c.rp, 2.0 * c.rp).df;
    } catch (const ConfigError&) {
    }
    if (!(std::abs(df - c.df_target) <= kDfTolerance))
      throw ConfigError(where(file, sz[k]), fmt::format("the generator cannot build N = {} at Df = {} (it reaches Df = {:.3f}; "
                                                        "allowed: within {} of the target)",
                                                        c.per_size[k].n, g6(c.df_target), df, kDfTolerance));
  }

  // The cases: N slowest, then G, then the realisation; seeds distinct over the whole campaign, and
  // the same for a run whatever M is (a campaign rerun with a larger M keeps its finished runs).
  long long point = 0;
  const std::string f = file.string();
  for (const Campaign::Size& size : c.per_size)
    for (std::size_t ig = 0; ig < size.shear_rates.size(); ++ig, ++point) {
      const long long N = size.n;
      const double G = size.shear_rates[ig];
      // The study block in the ratios (docs/study.md): (Ff/p)max = 120 pi mu G Rp^2.
      const double ffp = 120.0 * std::numbers::pi * c.mu * G * c.rp * c.rp;
      const double strain = c.cap_strain > 0.0 ? c.cap_strain : c.cap_time * G;
      for (long long r = 0; r < size.realisations; ++r) {
        const long long seed = c.seed + point * kSeedStride + r;
        Case cs;
        cs.id = batch::sanitize_id(fmt::format("N{}_G{}_r{:03d}", N, g6(G), r));
        for (const auto& o : c.sets) cs.add(o);
        const SourceMark m = mark_of(f, size.node);
        for (const std::string& s :
             {fmt::format("study.ffp_max_N={:.17g}", ffp), fmt::format("study.fn_ratio={:.17g}", c.fn_max / ffp),
              fmt::format("study.ft_ratio={:.17g}", c.ft_max / ffp), fmt::format("particles.radius_m={:.17g}", c.rp),
              fmt::format("fluid.viscosity_Pa_s={:.17g}", c.mu), fmt::format("aggregate.n={}", N),
              fmt::format("aggregate.df_target={:.17g}", c.df_target), fmt::format("aggregate.seed={}", seed),
              fmt::format("run.duration_strain={:.17g}", strain)})
          cs.add({s, m});
        cs.axes = {{"N", N}, {"G", G}, {"realisation", r}};
        c.case_list.push_back({{"id", cs.id}, {"N", N}, {"G_1_s", G}, {"seed", seed}, {"realisation", r},
                               {"cap_strain", strain}});
        c.cases.push_back(std::move(cs));
      }
    }
  // A case's id names its N and its G to 6 significant digits: a repeated size, or two rates that
  // agree to 6 digits, would share one case directory.
  const std::vector<long long> ns = sizes(c);
  const bool repeated_size = std::set<long long>(ns.begin(), ns.end()).size() != ns.size();
  std::set<std::string> ids;
  for (const auto& cs : c.cases)
    if (!ids.insert(cs.id).second)
      throw ConfigError(where(file, repeated_size ? root["sizes"] : root["shear_rates_1_s"]),
                        fmt::format("two (N, G) points give the same case '{}'; allowed: distinct sizes, and shear rates "
                                    "that differ within their first 6 significant digits",
                                    cs.id));
  return c;
}

std::size_t num_points(const Campaign& c) {
  std::size_t k = 0;
  for (const auto& s : c.per_size) k += s.shear_rates.size();
  return k;
}

/// Per size: N, its M and its shear rates (campaign.json `points`).
json points_json(const Campaign& c) {
  json p = json::array();
  for (const auto& s : c.per_size) p.push_back({{"N", s.n}, {"realisations", s.realisations}, {"shear_rates_1_s", s.shear_rates}});
  return p;
}

/// The run config every case starts from (each case sets its own study ratios, size, seed, cap).
std::string base_config(const Campaign& c) {
  return fmt::format(
      "# Written by `aggflow kernel` from {}: the run config every case of the campaign starts from.\n"
      "description: breakage-kernel campaign run\n"
      "study: {{ffp_max_N: 1.0e-10, fn_ratio: 1, ft_ratio: 1}}\n"
      "aggregate: {{type: tunable_fractal}}\n"
      "interactions:\n"
      "  - {{type: van_der_waals}}\n"
      "  - {{type: born_repulsion}}\n"
      "  - {{type: tangential_spring}}\n"
      "flow: {{type: {}}}\n"
      "integrator: {{type: overdamped}}\n"
      "neighbors: {{skin_rel: 0.5}}\n"
      "observables:\n"
      "  - {{type: morphology, stop_on_breakage: true}}\n"
      "outputs: []\n"
      "run: {{duration_strain: 1, checkpoint_interval_strain: 5}}\n",
      fs::path(c.file).filename().string(), c.flow);
}

}  // namespace

bool is_kernel_campaign(const YAML::Node& root) {
  return root.IsMap() && !root["base"] && root["sizes"] && root["shear_rates_1_s"];
}

KernelValidation kernel_validation(const std::string& file) {
  const Campaign c = load_campaign(file);
  KernelValidation v;
  v.base_yaml = base_config(c);
  v.runs = c.cases.size();
  // Realisations differ only by their seed, which the campaign parser has checked per size: the
  // first realisation of each (N, G) stands for all of them.
  for (const auto& cs : c.cases)
    if (cs.axes.value("realisation", 0) == 0) v.points.push_back(cs);
  return v;
}

int kernel_command(const BatchArgs& a) {
  const Campaign c = load_campaign(a.file);
  const fs::path out = a.out_dir.empty() ? fs::path("out") / fs::path(a.file).stem() : fs::path(a.out_dir);
  const json campaign = {{"campaign", fs::absolute(c.file).string()},
                         {"description", c.description},
                         {"material", {{"fn_max_N", c.fn_max}, {"ft_max_N", c.ft_max}, {"radius_m", c.rp}}},
                         {"fluid", {{"viscosity_Pa_s", c.mu}}},
                         {"flow", c.flow},
                         {"df_target", c.df_target},
                         {"sizes", sizes(c)},
                         {"shear_rates_1_s", c.shear_rates},
                         {"realisations", c.realisations},
                         {"points", points_json(c)},
                         {"cap", c.cap_strain > 0.0 ? json{{"strain", c.cap_strain}} : json{{"time_s", c.cap_time}}},
                         {"cases", c.case_list}};
  if (a.dry_run) {
    std::cout << campaign.dump(2) << '\n';
    return 0;
  }
  std::error_code ec;
  fs::create_directories(out / "cases", ec);
  if (ec) throw IoError("cannot create output directory '" + out.string() + "': " + ec.message());
  const RunLock lock(out, "aggflow kernel " + a.file);
  batch::write_atomic(out / "base.yaml", base_config(c));
  batch::write_atomic(out / "campaign.json", campaign.dump(2) + "\n");

  batch::RunnerOptions o;
  o.self_exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("cannot find this executable (/proc/self/exe): " + ec.message());
  o.base_config = fs::absolute(out / "base.yaml");
  o.global_args = a.global_args;
  o.out_dir = out;
  o.jobs = a.jobs > 0 ? a.jobs : std::max(1, c.jobs);

  const std::size_t n = c.cases.size();
  std::vector<std::size_t> to_run;
  std::size_t failed = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!batch::case_is_done(o, c.cases[i])) to_run.push_back(i);
  if (!a.quiet)
    std::cerr << fmt::format("aggflow kernel: {} runs ({} sizes, {} (N, G) points), {} already finished, "
                             "{} to run with {} at once -> {}\n",
                             n, c.per_size.size(), num_points(c), n - to_run.size(), to_run.size(), o.jobs,
                             out.string());
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t finished = 0;
  const bool completed = batch::run_cases(o, c.cases, to_run, [&](std::size_t i, const Record& r) {
    ++finished;
    if (r.state == "failed") ++failed;
    if (a.quiet) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = el / static_cast<double>(finished) * static_cast<double>(to_run.size() - finished);
    const std::string what = r.state == "done" ? (r.data.value("broke", false) ? "broke" : "whole at the cap")
                                               : r.state == "failed" ? "FAILED: " + r.data.value("reason", std::string()) : r.state;
    std::cerr << fmt::format("aggflow kernel: [{}/{}] {}: {} ({:.3g} s); elapsed {:.0f} s, ETA {:.0f} s\n", finished, to_run.size(),
                             c.cases[i].id, what, r.data.value("case_wall_time_s", 0.0), el, eta);
  });
  if (!completed) {
    std::cerr << "aggflow: kernel campaign interrupted; rerun the same command to resume (finished runs are kept)\n";
    return 130;
  }
  if (failed > 0) {
    std::cerr << fmt::format("aggflow: {} of {} runs failed (their stderr.log in {}/cases/); rerun to retry them; "
                             "no kernel written\n", failed, n, out.string());
    return 1;
  }
  if (a.no_report) {
    if (!a.quiet)
      std::cerr << "aggflow kernel: " << n << " runs finished; the kernel files: python3 tools/breakage_kernel.py "
                << out.string() << '\n';
    return 0;
  }
  if (!batch::run_report_script("breakage_kernel.py", {out.string()})) {
    std::cerr << "aggflow: the kernel files were not written; run: python3 tools/breakage_kernel.py " << out.string() << '\n';
    return 1;
  }
  if (!a.quiet) std::cerr << "aggflow kernel: " << n << " runs -> " << (out / "kernel.csv").string() << ", kernel.json\n";
  return 0;
}

}  // namespace aggflow
