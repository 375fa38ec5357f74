// Checkpoint and resume through the command line (docs/checkpoint.md): a run killed with SIGKILL or
// stopped with SIGTERM, then `aggflow resume`, ends with the outputs of the same run uninterrupted,
// bit for bit (free draining and LBM+IBM); a killed sweep resumes its unfinished case from its
// checkpoint; a corrupt checkpoint is refused.
#include "shell.hpp"
#include "temp_dir.hpp"

#include "aggflow/hdf5.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

using Catch::Matchers::Contains;
namespace fs = std::filesystem;
using aggflow::test::cli;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

fs::path scratch(const std::string& name) { return aggflow::test::unique_temp_dir("resume-" + name); }

const std::string kSource = AGGFLOW_SOURCE_DIR;

/// Start `aggflow ARGS...` in the background (output to /dev/null).
pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open("/dev/null", O_WRONLY);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(AGGFLOW_CLI)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(AGGFLOW_CLI, argv.data());
    _exit(127);
  }
  return pid;
}

/// Wait until `file` exists and then `extra` more, then send `sig`; returns the exit status.
int interrupt_after(pid_t pid, const fs::path& file, std::chrono::milliseconds extra, int sig) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(file) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(300)) {
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) return st;  // finished before: the caller's REQUIRE fails
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(extra);
  kill(pid, sig);
  int st = 0;
  waitpid(pid, &st, 0);
  return st;
}

std::vector<double> dataset(const fs::path& file, const std::string& name) {
  aggflow::h5::File f(file.string(), aggflow::h5::File::Mode::ReadOnly);
  return f.open_dataset(name).read_double();
}

nlohmann::json summary(const fs::path& dir) { return nlohmann::json::parse(slurp(dir / "summary.json")); }

/// The outputs of `a` and `b` are those of the same run: timeseries bytes, trajectory bits, the
/// summary's figures.
void check_same_run(const fs::path& a, const fs::path& b, const std::vector<std::string>& h5_files) {
  CHECK(slurp(a / "timeseries.csv") == slurp(b / "timeseries.csv"));
  for (const char* ds : {"particles/aggregate/position/value", "particles/aggregate/velocity/value",
                         "particles/aggregate/angular_velocity/value", "particles/aggregate/position/time",
                         "observables/df/value"}) {
    INFO(ds);
    CHECK(dataset(a / "trajectory.h5", ds) == dataset(b / "trajectory.h5", ds));
  }
  for (const auto& f : h5_files) {
    aggflow::h5::File fa((a / f).string(), aggflow::h5::File::Mode::ReadOnly);
    aggflow::h5::File fb((b / f).string(), aggflow::h5::File::Mode::ReadOnly);
    INFO(f);
    CHECK(fa.exists("fields"));
  }
  const auto sa = summary(a), sb = summary(b);
  for (const char* k : {"status", "df_final", "df_initial", "df_mean_last_rotation", "broke", "breakage_time_s", "steps",
                        "strain", "simulated_time_s"}) {
    INFO(k);
    CHECK(sa.value(k, nlohmann::json()) == sb.value(k, nlohmann::json()));
  }
  // the implicit integrator's counters cover the whole run, resumed or not (they are checkpointed;
  // the pattern analyses are this process's: a resumed run analyses its first pattern again)
  if (sa.contains("overdamped")) {
    auto oa = sa["overdamped"], ob = sb["overdamped"];
    oa.erase("preconditioner_pattern_analyses"), ob.erase("preconditioner_pattern_analyses");
    INFO(oa.dump() << "\n" << ob.dump());
    CHECK(oa == ob);
  }
  CHECK(sb["checkpoint"]["resumed_at_step"].is_number_integer());
}

}  // namespace

TEST_CASE("resume: the reference case killed with SIGKILL continues to the uninterrupted outputs, bit for bit", "[resume]") {
  const fs::path d = scratch("reference");
  // A strain of 0.3 (0.1 in the sanitizer build), a checkpoint every sixth of it.
  const double strain = aggflow::test::kSanitized ? 0.1 : 0.3;
  const std::vector<std::string> sets{"--set", "run.duration_strain=" + std::to_string(strain), "--set",
                                      "run.checkpoint_interval_strain=" + std::to_string(strain / 6), "-q"};
  std::vector<std::string> base{"run", kSource + "/configs/reference.yaml"};
  base.insert(base.end(), sets.begin(), sets.end());
  auto args = base;
  args.insert(args.end(), {"--out", (d / "whole").string()});
  int st = 0;
  waitpid(spawn(args), &st, 0);
  REQUIRE(WIFEXITED(st));
  REQUIRE(WEXITSTATUS(st) == 0);
  CHECK_FALSE(fs::exists(d / "whole" / "checkpoint.h5"));  // a completed run keeps none

  args = base;
  args.insert(args.end(), {"--out", (d / "killed").string()});
  st = interrupt_after(spawn(args), d / "killed" / "checkpoint.h5", std::chrono::milliseconds(300), SIGKILL);
  REQUIRE(WIFSIGNALED(st));
  REQUIRE(WTERMSIG(st) == SIGKILL);
  CHECK_FALSE(fs::exists(d / "killed" / "summary.json"));
  auto r = cli("resume " + (d / "killed").string() + " -q");
  INFO(r.out);
  REQUIRE(r.code == 0);
  check_same_run(d / "whole", d / "killed", {});
  // Nothing left to resume.
  auto again = cli("resume " + (d / "killed").string());
  CHECK(again.code == 0);
  CHECK_THAT(again.out, Contains("nothing to resume"));
}

namespace {
/// Run `base` whole and once killed with SIGKILL 200 ms after its first checkpoint, resume the
/// killed one and compare both bit for bit.
void kill_resume_compare(const fs::path& d, const std::vector<std::string>& base) {
  auto args = base;
  args.insert(args.end(), {"--out", (d / "whole").string()});
  int st = 0;
  waitpid(spawn(args), &st, 0);
  REQUIRE(WIFEXITED(st));
  REQUIRE(WEXITSTATUS(st) == 0);
  args = base;
  args.insert(args.end(), {"--out", (d / "killed").string()});
  st = interrupt_after(spawn(args), d / "killed" / "checkpoint.h5", std::chrono::milliseconds(200), SIGKILL);
  REQUIRE(WIFSIGNALED(st));
  auto r = cli("resume " + (d / "killed").string() + " -q");
  INFO(r.out);
  REQUIRE(r.code == 0);
  check_same_run(d / "whole", d / "killed", {});
}
}  // namespace

TEST_CASE("resume: the overdamped reference killed with SIGKILL continues bit for bit (the solver restarts at checkpoints)", "[resume][overdamped]") {
  // strain 4: long enough to be killed 200 ms after its first checkpoint (strain 1.5 took 0.3 s)
  kill_resume_compare(scratch("overdamped"),
                      {"run", kSource + "/configs/reference-overdamped.yaml", "--set", "run.duration_strain=4", "--set",
                       "run.until_steady=false", "--set", "run.checkpoint_interval_strain=0.5", "-q"});
}

TEST_CASE("resume: overdamped with inertia killed with SIGKILL continues bit for bit (velocities and spins checkpointed)",
          "[resume][overdamped]") {
  // (Ff/p)max = 1e-9 N, about 1,400 internal steps per unit strain: strain 8 takes about 1.5 s
  // (the sanitizer build, about 200 times slower here, runs strain 1.5 with checkpoints every 0.25)
  const std::string strain = aggflow::test::kSanitized ? "1.5" : "8";
  const std::string every = aggflow::test::kSanitized ? "0.25" : "0.5";
  kill_resume_compare(scratch("overdamped-inertia"),
                      {"run", kSource + "/configs/reference-overdamped.yaml", "--set", "run.duration_strain=" + strain,
                       "--set", "run.until_steady=false", "--set", "run.checkpoint_interval_strain=" + every, "--set",
                       "study.ffp_max_N=1e-9", "--set", "integrator.inertia=true", "-q"});
}

TEST_CASE("resume: overdamped stopped by SIGTERM resumes from its last scheduled checkpoint, bit for bit", "[resume][overdamped]") {
  // A checkpoint restarts CVODE: one written at the signal would make the resumed run another run,
  // so the interruption keeps the last scheduled one and the resume rolls back to it.
  const fs::path d = scratch("overdamped-sigterm");
  const std::vector<std::string> args{"run", kSource + "/configs/reference-overdamped.yaml", "--set", "run.duration_strain=4",
                                      "--set", "run.until_steady=false", "--set", "run.checkpoint_interval_strain=0.5",
                                      "-q", "--out"};
  auto whole = args, term = args;
  whole.push_back((d / "whole").string());
  term.push_back((d / "term").string());
  {
    int ws = 0;
    waitpid(spawn(whole), &ws, 0);
    REQUIRE((WIFEXITED(ws) && WEXITSTATUS(ws) == 0));
  }
  const int st = interrupt_after(spawn(term), d / "term" / "checkpoint.h5", std::chrono::milliseconds(150), SIGTERM);
  REQUIRE(WIFEXITED(st));
  REQUIRE(WEXITSTATUS(st) == 130);
  const auto s = summary(d / "term");
  CHECK(s["status"] == "interrupted");
  CHECK_THAT(s["message"].get<std::string>(), Contains("continues from the last scheduled checkpoint"));
  REQUIRE(cli("resume " + (d / "term").string() + " -q").code == 0);
  check_same_run(d / "whole", d / "term", {});
}

TEST_CASE("resume: SIGTERM checkpoints and exits 130, the resumed run matches the uninterrupted one", "[resume]") {
  const fs::path d = scratch("sigterm");
  const std::string common = kSource + "/configs/reference.yaml --set run.duration_strain=0.2 "
                                       "--set run.checkpoint_interval_strain=0 -q";
  REQUIRE(cli("run " + common + " --out " + (d / "whole").string()).code == 0);
  const pid_t pid = spawn({"run", kSource + "/configs/reference.yaml", "--set", "run.duration_strain=0.2", "--set",
                           "run.checkpoint_interval_strain=0", "-q", "--out", (d / "term").string()});
  const int st = interrupt_after(pid, d / "term" / "timeseries.csv", std::chrono::milliseconds(400), SIGTERM);
  REQUIRE(WIFEXITED(st));
  REQUIRE(WEXITSTATUS(st) == 130);
  REQUIRE(fs::exists(d / "term" / "checkpoint.h5"));  // written at the interruption
  CHECK(summary(d / "term")["status"] == "interrupted");
  REQUIRE(cli("resume " + (d / "term").string() + " -q").code == 0);
  check_same_run(d / "whole", d / "term", {});
}

TEST_CASE("resume: the reduced LBM+IBM case killed with SIGKILL continues bit for bit", "[resume]") {
  const fs::path d = scratch("lbm-ibm");
  const std::vector<std::string> run{"run", kSource + "/configs/lbm-ibm-aggregate-reduced.yaml", "--set",
                                     "run.duration_strain=0.004", "--set", "flow.field_interval=170", "--set",
                                     "run.checkpoint_interval_strain=0.0015", "-q", "--out"};
  auto whole = run, killed = run;
  whole.push_back((d / "whole").string());
  killed.push_back((d / "killed").string());
  int st = 0;
  waitpid(spawn(whole), &st, 0);
  REQUIRE(WIFEXITED(st));
  REQUIRE(WEXITSTATUS(st) == 0);
  st = interrupt_after(spawn(killed), d / "killed" / "checkpoint.h5", std::chrono::milliseconds(500), SIGKILL);
  REQUIRE(WIFSIGNALED(st));
  auto r = cli("resume " + (d / "killed").string() + " -q");
  INFO(r.out);
  REQUIRE(r.code == 0);
  check_same_run(d / "whole", d / "killed", {"fluid.h5", "fluid-perturbation.h5"});
  for (const char* f : {"fluid.h5", "fluid-perturbation.h5"}) {
    INFO(f);
    const std::string ds = std::string(f) == "fluid.h5" ? "fields/step_000000170/velocity"
                                                        : "fields/step_000000170/velocity_perturbation";
    CHECK(dataset(d / "whole" / f, ds) == dataset(d / "killed" / f, ds));
  }
  CHECK(slurp(d / "whole" / "fluid.xdmf") == slurp(d / "killed" / "fluid.xdmf"));
  CHECK(summary(d / "whole")["lbm"]["lattice_steps"] == summary(d / "killed")["lbm"]["lattice_steps"]);
}

TEST_CASE("resume: a killed sweep continues its unfinished case from the checkpoint, results.csv is unchanged", "[resume][sweep]") {
  const fs::path d = scratch("sweep");
  std::ofstream(d / "sweep.yaml") << "base: " << kSource << "/configs/reference.yaml\n"
                                  << "set: {run.duration_strain: 0.3, run.checkpoint_interval_strain: 0.05, "
                                     "run.sample_interval_strain: 0.01}\n"
                                  << "axes: {study.aggregate: [1, 2]}\n";
  const std::string sweep = (d / "sweep.yaml").string();
  REQUIRE(cli("sweep " + sweep + " --out " + (d / "whole").string() + " --jobs 1 --no-report").code == 0);
  const pid_t pid = spawn({"sweep", sweep, "--out", (d / "killed").string(), "--jobs", "1", "--no-report"});
  const int st = interrupt_after(pid, d / "killed" / "cases" / "a01" / "checkpoint.h5", std::chrono::milliseconds(200),
                                 SIGKILL);
  REQUIRE(WIFSIGNALED(st));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the orphaned case sees SIGTERM and checkpoints
  auto r = cli("sweep " + sweep + " --out " + (d / "killed").string() + " --jobs 1 --no-report");
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(slurp(d / "whole" / "results.csv") == slurp(d / "killed" / "results.csv"));
  // The first case was continued, not run again.
  CHECK_THAT(slurp(d / "killed" / "cases" / "a01" / "run.log"), Contains("resumed at step"));
  check_same_run(d / "whole" / "cases" / "a01", d / "killed" / "cases" / "a01", {});
}

TEST_CASE("resume: a corrupt checkpoint or a directory without one is refused with exit 2", "[resume]") {
  const fs::path d = scratch("refused");
  auto none = cli("resume " + (d / "nothing").string());
  CHECK(none.code == 2);
  CHECK_THAT(none.out, Contains("no checkpoint"));
  // An interrupted run whose checkpoint is then damaged.
  const pid_t pid = spawn({"run", kSource + "/configs/reference.yaml", "--set", "run.duration_strain=0.2", "--set",
                           "run.checkpoint_interval_strain=0", "-q", "--out", (d / "run").string()});
  const int st = interrupt_after(pid, d / "run" / "timeseries.csv", std::chrono::milliseconds(300), SIGTERM);
  REQUIRE(WIFEXITED(st));
  REQUIRE(fs::exists(d / "run" / "checkpoint.h5"));
  const std::string ts = slurp(d / "run" / "timeseries.csv");
  fs::resize_file(d / "run" / "checkpoint.h5", fs::file_size(d / "run" / "checkpoint.h5") - 4096);
  auto r = cli("resume " + (d / "run").string());
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Contains("checkpoint"));
  CHECK(slurp(d / "run" / "timeseries.csv") == ts);  // nothing was touched
}
