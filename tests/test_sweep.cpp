// `aggflow sweep` and `aggflow compare` as a user meets them (docs/studies.md): grid
// expansion, the results.csv contract, resume after a kill, a failing case among good ones, MPI
// ranks against --jobs, the report scripts. Runs are tiny (strain 0.002-0.02, no trajectory output).
#include "shell.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {
using aggflow::test::cli;
using aggflow::test::sh;
using Result = aggflow::test::ShellResult;
std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> r;
  std::stringstream ss(s);
  std::string l;
  while (std::getline(ss, l))
    if (!l.empty()) r.push_back(l);
  return r;
}
std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> r;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) r.push_back(f);
  if (!line.empty() && line.back() == ',') r.emplace_back();
  return r;
}
const std::string kHeader = "case,aggregate,ffp_max_N,fn_ratio,ft_ratio,outcome,mean_df,breakage_time_s,df_before_breakage";
const std::string kReference = std::string(AGGFLOW_SOURCE_DIR) + "/configs/reference.yaml";

// A fresh directory holding `sweep.yaml` with the given body (base: the reference config).
fs::path sweep_file(const std::string& name, const std::string& body, const std::string& kind = "sweep") {
  const fs::path d = fs::path(AGGFLOW_BINARY_DIR) / "test-out" / "sweep" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / (kind + ".yaml")) << "base: " << kReference << "\n" << body;
  return d;
}
const std::string kTiny = "set: {run.duration_strain: 0.002, outputs: [], run.sample_interval_strain: 0.001}\n";
bool have_matplotlib() { return sh("/usr/bin/python3 -c 'import matplotlib, numpy'").code == 0; }
}  // namespace

TEST_CASE("sweep: the grid is the product of the axes, zip groups vary together", "[sweep]") {
  const fs::path d = sweep_file("grid", kTiny +
                                            "axes:\n  study.aggregate: [1, 2]\n  study.ffp_max_N: [1.0e-10]\n"
                                            "  study.fn_max_N: [1.0e-9, 1.0e-11]\n"
                                            "zip:\n  - {study.ft_ratio: [0.1, 1], run.sample_interval_strain: [0.001, 0.002]}\n"
                                            "cases:\n  - {id: extra, set: {study.aggregate: 7}}\n");
  auto r = cli("sweep " + (d / "sweep.yaml").string() + " --dry-run");
  INFO(r.out);
  REQUIRE(r.code == 0);
  auto j = nlohmann::json::parse(r.out);
  const auto& c = j["cases"];
  REQUIRE(c.size() == 2 * 1 * 2 * 2 + 1);
  // First axis slowest; (Fn)max in N becomes the ratio to this case's (Ff/p)max.
  CHECK(c[0]["id"] == "a01_ffp1.0e-10_Fn1.0e-9_ft0.1_sample_interval_strain0.001");
  CHECK(c[1]["id"] == "a01_ffp1.0e-10_Fn1.0e-9_ft1_sample_interval_strain0.002");
  CHECK(c[2]["id"] == "a01_ffp1.0e-10_Fn1.0e-11_ft0.1_sample_interval_strain0.001");
  CHECK(c[4]["id"] == "a02_ffp1.0e-10_Fn1.0e-9_ft0.1_sample_interval_strain0.001");
  CHECK(c[8]["id"] == "extra");
  const auto sets = c[2]["sets"].get<std::vector<std::string>>();
  CHECK(sets.front() == "run.duration_strain=0.002");  // the common overrides come first
  CHECK(std::find(sets.begin(), sets.end(), "study.fn_ratio=0.1") != sets.end());
  CHECK(std::find(sets.begin(), sets.end(), "study.aggregate=1") != sets.end());
  CHECK(std::find(sets.begin(), sets.end(), "run.sample_interval_strain=0.001") != sets.end());

  auto bad = sweep_file("grid-bad", "axes: {study.aggregate: []}\n");
  auto rb = cli("sweep " + (bad / "sweep.yaml").string() + " --dry-run");
  CHECK(rb.code == 2);
  CHECK_THAT(rb.out, Contains("sweep.yaml:2:25: axis 'study.aggregate' needs a non-empty list of values"));
}

TEST_CASE("sweep: merge_equal_ratios runs a case once per force ratios and reports it under each (Ff/p)max",
          "[sweep]") {
  // (F*n, F*t) = (0.01, 0.01) at (Ff/p)max = 1e-9 N and 1e-10 N is one inertia-free case: it breaks
  // at the same strain, at ten times the time at the tenfold slower shear. (1, 1) runs on its own.
  const std::string od = std::string(AGGFLOW_SOURCE_DIR) + "/configs/reference-overdamped.yaml";
  const fs::path d = fs::path(AGGFLOW_BINARY_DIR) / "test-out" / "sweep" / "merge";
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "sweep.yaml") << "base: " << od << "\nmerge_equal_ratios: true\n"
                                  << "set:\n  run.duration_strain: 3\n  run.until_steady: false\n  outputs: []\n"
                                     "  observables[0].stop_on_breakage: true\n"
                                     "zip:\n  - study.ffp_max_N: [1.0e-9, 1.0e-10, 1.0e-10]\n"
                                     "    study.fn_max_N: [1.0e-11, 1.0e-12, 1.0e-10]\n"
                                     "    study.ft_max_N: [1.0e-11, 1.0e-12, 1.0e-10]\n";
  auto r = cli("sweep " + (d / "sweep.yaml").string() + " --out " + (d / "out").string() + " --jobs 2 --no-report");
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Contains("3 cases (1 reported from a case of equal force ratios)"));
  CHECK_THAT(r.out, Contains("2 to run"));
  auto res = lines(slurp(d / "out" / "results.csv"));
  REQUIRE(res.size() == 4);
  CHECK(res[0] == kHeader + ",ran_as");
  const auto a = fields(res[1]), b = fields(res[2]), c = fields(res[3]);
  REQUIRE((a.size() == 10 && b.size() == 10 && c.size() == 10));
  CHECK(a[9].empty());
  CHECK(b[9] == a[0]);  // reported from the first
  CHECK(c[9].empty());
  CHECK(b[2] == "1e-10");  // its own (Ff/p)max, the ratios and outcome of the run
  CHECK(a[5] == "broke");
  CHECK(b[5] == "broke");
  CHECK(b[3] == a[3]);
  CHECK(std::stod(b[8]) == std::stod(a[8]));
  CHECK(std::stod(b[7]) == Approx(10.0 * std::stod(a[7])).epsilon(1e-12));
  CHECK(!fs::exists(d / "out" / "cases" / b[0]));  // never run
  CHECK(fs::exists(d / "out" / "cases" / c[0] / "summary.json"));
  auto j = nlohmann::json::parse(slurp(d / "out" / "sweep.json"));
  CHECK(j["cases"][1]["ran_as"] == a[0]);

  // With inertia the shear rate matters: refused where the key stands.
  std::ofstream(d / "explicit.yaml") << "base: " << kReference << "\nmerge_equal_ratios: true\n"
                                     << "axes: {study.ffp_max_N: [1.0e-9, 1.0e-10]}\n";
  auto bad = cli("sweep " + (d / "explicit.yaml").string() + " --dry-run");
  CHECK(bad.code == 2);
  CHECK_THAT(bad.out, Contains("explicit.yaml:2:21: merge_equal_ratios needs the inertia-free integrator"));
}

TEST_CASE("sweep: results.csv has exactly the contract's columns, a failing case does not stop the others", "[sweep]") {
  const fs::path d = sweep_file("fail", kTiny +
                                            "cases:\n  - {id: ok1, set: {study.aggregate: 1}}\n"
                                            "  - {id: blowup, set: {run.dt_s: 1.0e-6, run.accept_unstable_dt: true}}\n"
                                            "  - {id: ok2, set: {study.aggregate: 2, study.fn_ratio: 0.1}}\n");
  auto r = cli("sweep " + (d / "sweep.yaml").string() + " --out " + (d / "out").string() + " --jobs 2 --no-report");
  INFO(r.out);
  CHECK(r.code == 1);
  CHECK_THAT(r.out, Contains("1 of 3 cases failed"));
  auto res = lines(slurp(d / "out" / "results.csv"));
  REQUIRE(res.size() == 3);
  CHECK(res[0] == kHeader);
  CHECK(fields(res[1])[0] == "ok1");
  CHECK(fields(res[2])[0] == "ok2");
  for (std::size_t i = 1; i < res.size(); ++i) {
    auto f = fields(res[i]);
    REQUIRE(f.size() == 9);
    CHECK((f[5] == "survived" || f[5] == "broke"));
  }
  CHECK(fields(res[1])[1] == "1");
  CHECK(fields(res[1])[2] == "1e-10");
  CHECK(fields(res[1])[3] == "10");
  CHECK(fields(res[1])[4] == "0.1");
  CHECK(fields(res[2])[3] == "0.1");
  auto fail = lines(slurp(d / "out" / "failures.csv"));
  REQUIRE(fail.size() == 2);
  CHECK(fail[0] == "case,status,exit_code,reason");
  CHECK(fail[1].rfind("blowup,unstable,3,", 0) == 0);
  CHECK(fs::exists(d / "out" / "cases" / "ok2" / "summary.json"));
  CHECK(fs::exists(d / "out" / "cases" / "ok2" / "timeseries.csv"));
}

TEST_CASE("sweep: killed mid-way, a rerun resumes without re-running finished cases", "[sweep]") {
  const fs::path d = sweep_file("resume",
                                "set: {run.duration_strain: 0.02, outputs: [], run.sample_interval_strain: 0.005}\n"
                                "axes: {study.aggregate: [1, 2, 3, 4]}\n");
  const fs::path out = d / "out";
  const std::string sweep = (d / "sweep.yaml").string(), outs = out.string();
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    int fd = ::open("/dev/null", O_WRONLY);
    dup2(fd, 2);
    execl(AGGFLOW_CLI, AGGFLOW_CLI, "sweep", sweep.c_str(), "--out", outs.c_str(), "--jobs", "1", "--no-report", (char*)nullptr);
    _exit(127);
  }
  // Wait until at least one case has finished, then kill the sweep outright.
  auto done_rows = [&] { return lines(slurp(out / "results.csv")).size(); };
  const auto t0 = std::chrono::steady_clock::now();
  while (done_rows() < 2 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
  const auto rows_before = done_rows() - 1;
  INFO("finished before the kill: " << rows_before);
  REQUIRE(rows_before >= 1);
  REQUIRE(rows_before < 4);  // the kill came mid-way
  std::map<std::string, fs::file_time_type> mtimes;
  for (const auto& l : lines(slurp(out / "results.csv")))
    if (l != kHeader) mtimes[fields(l)[0]] = fs::last_write_time(out / "cases" / fields(l)[0] / "summary.json");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // let the orphaned case see SIGTERM and stop

  auto r = cli("sweep " + sweep + " --out " + outs + " --jobs 2 --no-report");
  INFO(r.out);
  CHECK(r.code == 0);
  // (The orphaned case may have finished in the moment before its SIGTERM: then it counts too.)
  const auto pos = r.out.find(" already finished");
  REQUIRE(pos != std::string::npos);
  const auto comma = r.out.rfind(", ", pos);
  CHECK(std::stoul(r.out.substr(comma + 2, pos - comma - 2)) >= rows_before);
  auto res = lines(slurp(out / "results.csv"));
  REQUIRE(res.size() == 5);
  CHECK(res[0] == kHeader);
  CHECK(fields(res[1])[0] == "a01");
  CHECK(fields(res[4])[0] == "a04");
  for (const auto& [id, t] : mtimes) {
    INFO(id);
    CHECK(fs::last_write_time(out / "cases" / id / "summary.json") == t);
  }
  // A third run has nothing to do.
  auto again = cli("sweep " + sweep + " --out " + outs + " --no-report");
  CHECK(again.code == 0);
  CHECK_THAT(again.out, Contains("4 already finished, 0 to run"));
}

TEST_CASE("sweep: SIGTERM stops the running cases, keeps the finished ones and exits 130", "[sweep]") {
  const fs::path d = sweep_file("sigterm",
                                "set: {run.duration_strain: 0.05, outputs: [], run.sample_interval_strain: 0.005}\n"
                                "axes: {study.aggregate: [1, 2, 3]}\n");
  const fs::path out = d / "out", err = d / "stderr.txt";
  const std::string sweep = (d / "sweep.yaml").string(), outs = out.string(), errs = err.string();
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    int fd = ::open(errs.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 2);
    execl(AGGFLOW_CLI, AGGFLOW_CLI, "sweep", sweep.c_str(), "--out", outs.c_str(), "--no-report", (char*)nullptr);
    _exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (lines(slurp(out / "results.csv")).size() < 2 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, SIGTERM);
  int st = 0;
  waitpid(pid, &st, 0);
  REQUIRE(WIFEXITED(st));
  CHECK(WEXITSTATUS(st) == 130);
  CHECK_THAT(slurp(err), Contains("sweep interrupted:"));
  CHECK_THAT(slurp(err), Contains("rerun the same command to resume"));
  const auto res = lines(slurp(out / "results.csv"));
  CHECK(res.size() >= 2);
  CHECK(res.size() < 4);
  // The case that was running (if the signal did not fall between two cases) recorded `interrupted`
  // and is neither a result nor a failure.
  for (std::size_t k = res.size(); k <= 3; ++k) {
    const fs::path s = out / "cases" / ("a0" + std::to_string(k)) / "summary.json";
    if (fs::exists(s)) CHECK(nlohmann::json::parse(slurp(s))["status"] == "interrupted");
  }
  CHECK(lines(slurp(out / "failures.csv")).size() == 1);
}

TEST_CASE("sweep: mpirun -np 2 writes the same results.csv as --jobs 2", "[sweep]") {
  const fs::path d = sweep_file("mpi", kTiny + "axes: {study.aggregate: [1, 2, 3], study.fn_ratio: [10, 0.1]}\n");
  const std::string sweep = (d / "sweep.yaml").string();
#if defined(__SANITIZE_ADDRESS__)
  WARN("SKIPPED in the sanitizer build: MPI_Init of the (uninstrumented) OpenMPI under AddressSanitizer is not "
       "what this build checks; the default build runs this test");
  return;
#endif
  auto probe = sh("mpirun --allow-run-as-root --oversubscribe -np 2 true");
  if (probe.code != 0) {
    WARN("SKIPPED: mpirun is not usable here (" << probe.out << "); the MPI spread of sweep cases is untested");
    return;
  }
  auto j = cli("sweep " + sweep + " --out " + (d / "jobs").string() + " --jobs 2 --no-report");
  INFO(j.out);
  REQUIRE(j.code == 0);
  // ASAN_OPTIONS: OpenMPI's own allocations would count as leaks in the sanitizer build.
  auto m = sh("ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -np 2 " + std::string(AGGFLOW_CLI) +
              " sweep " + sweep + " --out " + (d / "mpi").string() + " --no-report");
  INFO(m.out);
  REQUIRE(m.code == 0);
  CHECK_THAT(m.out, Contains("on 2 MPI ranks"));
  CHECK_THAT(m.out, Contains("[rank 1]"));
  const auto a = slurp(d / "jobs" / "results.csv"), b = slurp(d / "mpi" / "results.csv");
  CHECK(lines(a).size() == 7);
  CHECK(a == b);
}

TEST_CASE("sweep_report.py and aggflow compare write their tables and plots", "[sweep]") {
  const fs::path d = sweep_file("report", kTiny + "axes: {study.aggregate: [1, 2], study.fn_ratio: [10, 0.1]}\n");
  auto r = cli("sweep " + (d / "sweep.yaml").string() + " --out " + (d / "out").string() + " --jobs 2 --no-report");
  INFO(r.out);
  REQUIRE(r.code == 0);

  const fs::path c = sweep_file("compare", kTiny +
                                               "variants:\n  - {name: study, set: {integrator.position_update: study}}\n"
                                               "  - {name: euler, overlay: {integrator: {position_update: euler}}}\n",
                                "compare");
  auto rc = cli("compare " + (c / "compare.yaml").string() + " --out " + (c / "out").string());
  INFO(rc.out);
  REQUIRE(rc.code == 0);
  auto t = lines(slurp(c / "out" / "comparison.csv"));
  REQUIRE(t.size() == 3);
  CHECK(t[0].rfind("variant,status,df_initial,df_final,df_mean_last_rotation,broke,breakage_time_s", 0) == 0);
  CHECK(t[1].rfind("study,completed,", 0) == 0);
  CHECK(t[2].rfind("euler,completed,", 0) == 0);
  CHECK(fs::exists(c / "out" / "comparison.md"));
  // Without python the command still succeeds with its tables, and warns (finished variants are skipped).
  auto nopy = sh("AGGFLOW_PYTHON=/nonexistent/python3 " + std::string(AGGFLOW_CLI) + " compare " + (c / "compare.yaml").string() +
                 " --out " + (c / "out").string());
  CHECK(nopy.code == 0);
  CHECK_THAT(nopy.out, Contains("2 variants, 0 to run"));
  CHECK_THAT(nopy.out, Contains("warning: compare_report.py did not finish"));
  CHECK(lines(slurp(c / "out" / "comparison.csv")).size() == 3);
  auto sets = nlohmann::json::parse(slurp(c / "out" / "cases" / "euler" / "summary.json"));
  CHECK(sets["config"]["integrator"]["position_update"] == "euler");

  if (!have_matplotlib()) {
    WARN("SKIPPED: /usr/bin/python3 lacks numpy/matplotlib; the report scripts are untested");
    return;
  }
  CHECK(fs::exists(c / "out" / "df_t.png"));
  auto rep = sh("/usr/bin/python3 " + std::string(AGGFLOW_SOURCE_DIR) + "/tools/sweep_report.py " + (d / "out").string());
  INFO(rep.out);
  REQUIRE(rep.code == 0);
  for (const char* f : {"report.md", "table_outcome.csv", "table_df_before_breakage.csv", "df_t_grid.png",
                        "mean_df_vs_ft.png", "mean_df_vs_ft_over_fn.png"}) {
    INFO(f);
    CHECK(fs::exists(d / "out" / "report" / f));
  }
  CHECK_THAT(slurp(d / "out" / "report" / "report.md"), Contains("| a1 |"));
}
