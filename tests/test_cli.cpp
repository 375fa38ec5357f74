// The command line as a user meets it: messages, exit codes, outputs (README.md, docs/reliability.md).
#include "shell.hpp"
#include "temp_dir.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <set>
#include <sys/wait.h>
#include <vector>

using Catch::Matchers::Contains;
namespace fs = std::filesystem;
using namespace aggflow;

namespace {
using test::cli;
std::string data(const std::string& f) { return std::string(AGGFLOW_SOURCE_DIR) + "/tests/data/" + f; }
std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
}  // namespace

TEST_CASE("validate: a misspelt key names the fix at FILE:LINE:COLUMN", "[cli]") {
  auto r = cli("validate " + data("misspelt-key.yaml"));
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains(data("misspelt-key.yaml") + ":7:31: unknown key 'k_tt' in interactions[2] (interaction "
                                                         "'tangential_spring'); did you mean 'k_t'?"));
}

TEST_CASE("validate: an unknown type lists the valid ones with their origin", "[cli]") {
  auto r = cli("validate " + data("unknown-type.yaml"));
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains(data("unknown-type.yaml") + ":3:9: unknown flow type 'free_drainage'; valid types: "));
  CHECK_THAT(r.out, Contains("free_draining (built-in)"));
  CHECK_THAT(r.out, Contains("did you mean 'free_draining'?"));
}

TEST_CASE("validate: an out-of-range value names the allowed range", "[cli]") {
  auto r = cli("validate " + data("out-of-range.yaml"));
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains(data("out-of-range.yaml") + ":5:14: 'aggregate' = 11 is out of range; allowed: [1, 10]"));
}

TEST_CASE("validate: a step above the stability bound is refused with the bound", "[cli]") {
  auto r = cli("validate " + data("unstable-dt.yaml"));
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains(data("unstable-dt.yaml") + ":3:9: run.dt_s = 1e-07 s exceeds the stability bound"));
  auto ok = cli("validate " + data("unstable-dt.yaml") + " --set run.accept_unstable_dt=true");
  CHECK(ok.code == 0);
}

TEST_CASE("validate accepts every shipped config, sweep and compare file", "[cli]") {
  int studies = 0;
  std::vector<fs::path> files;  // the configs, and the sweep files of the shipped studies (studies/)
  for (const char* dir : {"configs", "studies"})
    for (const auto& e : fs::recursive_directory_iterator(fs::path(AGGFLOW_SOURCE_DIR) / dir)) files.push_back(e.path());
  for (const auto& path : files) {
    const fs::directory_entry e(path);
    // the plugin config needs the example plugin built out of tree (plugin:run_example validates it)
    if (e.path().extension() != ".yaml" || e.path().string().find("plugin") != std::string::npos ||
        e.path().parent_path().filename() == "aggregates")
      continue;
    INFO(e.path().string());
    auto r = cli("validate " + e.path().string());
    INFO(r.out);
    CHECK(r.code == 0);
    if (r.out.find(" cases of ") != std::string::npos || r.out.find(" case of ") != std::string::npos) ++studies;
  }
  CHECK(studies >= 4 + 30);  // sweep-study, sweep-reduced, compare-coupling, compare-integrators; studies/
}

namespace {
// A file `name` with `body` in a fresh directory of this process.
std::string write_file(const fs::path& dir, const std::string& name, const std::string& body) {
  std::ofstream(dir / name) << body;
  return (dir / name).string();
}
const std::string kReference = std::string(AGGFLOW_SOURCE_DIR) + "/configs/reference.yaml";
}  // namespace

TEST_CASE("validate: a sweep's bad axis value is reported in the sweep file, with its cases", "[cli]") {
  const auto d = test::unique_temp_dir("validate-sweep-axis");
  const auto f = write_file(d, "sweep.yaml",
                            "base: " + kReference + "\n"
                            "set: {run.duration_strain: 0.002}\n"
                            "axes:\n"
                            "  study.aggregate: [1, 2]\n"
                            "  study.fn_ratio: [10, -1]\n");
  auto r = cli("validate " + f);
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains(f + ":5:24: 'fn_ratio' = -1 is out of range; allowed: (0, inf) [cases a01_fn-1, a02_fn-1]"));
  CHECK(r.out.find("fn10") == std::string::npos);  // the good cases say nothing
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);  // and the bad value is not also "missing"
}

TEST_CASE("validate: an error of a sweep's base config points into the base config, once", "[cli]") {
  const auto d = test::unique_temp_dir("validate-sweep-base");
  const std::string base = data("out-of-range.yaml");
  const auto f = write_file(d, "sweep.yaml", "base: " + base + "\naxes: {run.seed: [1, 2, 3]}\n");
  auto r = cli("validate " + f);
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains(base + ":5:14: 'aggregate' = 11 is out of range; allowed: [1, 10] [all 3 cases]"));
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
}

TEST_CASE("validate: a sweep's bad `set:` entry and a compare overlay's misspelt key point into their file", "[cli]") {
  const auto d = test::unique_temp_dir("validate-set-overlay");
  const auto sw = write_file(d, "sweep.yaml",
                             "base: " + kReference + "\n"
                             "set:\n"
                             "  - run.duration_strain=abc\n"
                             "axes: {run.seed: [1]}\n");
  auto r = cli("validate " + sw);
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains(sw + ":3:5: 'duration_strain' must be a real number, got 'abc'"));

  const auto cmp = write_file(d, "compare.yaml",
                              "base: " + kReference + "\n"
                              "variants:\n"
                              "  - {name: a, set: {run.duration_strain: 0.001}}\n"
                              "  - name: b\n"
                              "    overlay:\n"
                              "      integrator: {position_updat: euler}\n");
  r = cli("validate " + cmp);
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains(cmp + ":6:36: unknown key 'position_updat' in integrator") &&
                        Contains("did you mean 'position_update'?") && Contains("[case b]"));

  // an overlay in a file of its own: the diagnostic points into that file
  const auto ov = write_file(d, "overlay.yaml", "run:\n  dt_s: -1.0e-9\n");
  const auto cmp2 = write_file(d, "compare2.yaml", "base: " + kReference + "\nvariants: [{name: a, overlay: overlay.yaml}]\n");
  r = cli("validate " + cmp2);
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains(ov + ":2:9: 'dt_s' = -1e-09 is out of range"));

  const auto ok = write_file(d, "ok.yaml", "base: " + kReference + "\nvariants: [{name: a}, {name: b, set: [run.seed=2]}]\n");
  r = cli("validate " + ok);
  INFO(r.out);
  CHECK(r.code == 0);
  CHECK_THAT(r.out, Contains("ok (compare of 2 cases of "));
}

TEST_CASE("validate: a kernel campaign is checked by its own keys and one run config per (N, G)", "[cli]") {
  const auto d = test::unique_temp_dir("validate-kernel");
  const std::string head =
      "material: {fn_max_N: 1.0e-9, ft_max_N: 1.0e-11, radius_m: 1.0e-6}\n"
      "fluid: {viscosity_Pa_s: 1.0e-3}\n"
      "flow: free_draining\n"
      "sizes: [20]\n"
      "shear_rates_1_s: [1000, 3000]\n"
      "df_target: 2.3\n"
      "realisations: 3\n"
      "cap_strain: 2\n";
  const auto ok = write_file(d, "ok.yaml", head);
  auto r = cli("validate " + ok);
  INFO(r.out);
  CHECK(r.code == 0);
  CHECK_THAT(r.out, Contains("kernel campaign of 6 runs, 2 (N, G) points checked"));

  // a misspelt key of a run config, in the campaign's `set:`: reported at its line, once for all points
  const auto bad_set = write_file(d, "bad-set.yaml", head + "set:\n  interactions[2].frm: split\n");
  r = cli("validate " + bad_set);
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains(bad_set + ":10:") && Contains("unknown key 'frm'") && Contains("did you mean 'form'?") &&
                        Contains("[both cases]"));

  // the campaign's own mistake (G <= 0), before any run config is built
  std::string neg = head;
  neg.replace(neg.find("[1000, 3000]"), 12, "[1000, -3]  ");
  const auto bad_g = write_file(d, "bad-g.yaml", neg);
  r = cli("validate " + bad_g);
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains(bad_g + ":5:"));
}

TEST_CASE("validate: a sweep file's own mistakes are reported at their line", "[cli]") {
  const auto d = test::unique_temp_dir("validate-sweep-file");
  const auto f = write_file(d, "sweep.yaml", "base: " + kReference + "\njobs: two\naxes: {run.seed: [1]}\n");
  auto r = cli("validate " + f);
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains(f + ":2:7: `jobs:` must be a positive integer"));
  const auto g = write_file(d, "typo.yaml", "base: " + kReference + "\naxis: {run.seed: [1]}\n");
  r = cli("validate " + g);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains(g + ":2:1: unknown key 'axis' in a sweep file; allowed: "));
  CHECK_THAT(cli("validate " + (d / "missing.yaml").string()).out, Contains("missing.yaml:1:1: no such config file"));
}

TEST_CASE("list --json gives every component with all parameter fields", "[cli]") {
  auto r = cli("list --json");
  REQUIRE(r.code == 0);
  auto j = nlohmann::json::parse(r.out);
  REQUIRE(j.is_array());
  std::set<std::string> names;
  for (const auto& c : j) {
    names.insert(c["name"].get<std::string>());
    for (const char* k : {"name", "interface", "origin", "summary", "parameters"}) CHECK(c.contains(k));
    CHECK(!c["summary"].get<std::string>().empty());
    for (const auto& p : c["parameters"]) {
      for (const char* k : {"name", "type", "unit", "default", "range", "doc"}) CHECK(p.contains(k));
      CHECK(!p["doc"].get<std::string>().empty());
    }
  }
  for (const char* n : {"free_draining", "semi_implicit", "van_der_waals", "born_repulsion", "tangential_spring",
                        "tunable_fractal", "from_file", "morphology", "h5md"})
    CHECK(names.count(n));
}

TEST_CASE("docs/components.md is current", "[cli]") {
  auto r = cli("list --markdown");
  REQUIRE(r.code == 0);
  const std::string doc = slurp(fs::path(AGGFLOW_SOURCE_DIR) / "docs" / "components.md");
  INFO("regenerate with: build/aggflow list --markdown > docs/components.md");
  CHECK(doc == r.out);
}

TEST_CASE("run with zero duration characterises the initial aggregate", "[cli]") {
  const fs::path out = test::unique_temp_dir("zero-duration");
  auto r = cli("run " + std::string(AGGFLOW_SOURCE_DIR) +
               "/configs/reference.yaml --set study.aggregate=3 --set run.duration_strain=0 -q --out " + out.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  for (const char* k : {"n_particles", "df_initial", "rg_initial_m", "df_final", "df_mean_last_rotation", "broke",
                        "breakage_time_s", "df_before_breakage", "steps", "simulated_time_s", "strain", "wall_time_s",
                        "peak_memory_MiB", "config"})
    CHECK(j.contains(k));
  CHECK(j["n_particles"] == 50);
  CHECK(j["steps"] == 0);
  CHECK(j["df_initial"].get<double>() == Approx(2.30).margin(0.01));
  CHECK(j["df_mean_last_rotation"].is_null());
  CHECK(j["config"]["aggregate"]["reference"] == 3);
  CHECK(j["config"]["run"]["check_interval"] == 1);  // defaults are echoed too
  const std::string ts = slurp(out / "timeseries.csv");
  CHECK(ts.rfind("time_s,strain,df,rg_m,n_clusters", 0) == 0);
}

TEST_CASE("bad input exits non-zero with one line on stderr", "[cli]") {
  auto r = cli("run /nonexistent.yaml");
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains("/nonexistent.yaml:1:1: no such config file"));
  auto p = cli("list --plugin /nonexistent/x.so");
  CHECK(p.code == 5);
}
