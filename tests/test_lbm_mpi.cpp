// The lattice split over MPI ranks (docs/lbm.md, "Across machines with MPI"), through the command line
// as a user runs it: `mpirun -np K aggflow run CONFIG`. The slabs change where a node is computed,
// never how, and the immersed boundary sums its interpolations per stencil row, so 2 and 4 ranks give
// one rank's results: the validation cases to round-off (bit for bit where no sum over the lattice
// enters), the reduced LBM+IBM aggregate run's Df(t), trajectory and fluid fields bit for bit,
// particles carried across slab faces (each rank working on its own markers) bit for bit, and a
// run stopped and resumed on 2 ranks continues to the same outputs. Runs are small (seconds).
#include "shell.hpp"
#include "temp_dir.hpp"

#include "aggflow/hdf5.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

using Catch::Matchers::Contains;
namespace fs = std::filesystem;
using aggflow::test::cli;
using aggflow::test::sh;

namespace {

const std::string kSource = AGGFLOW_SOURCE_DIR;
// One OpenMP thread per rank (2 cores); ASAN_OPTIONS: OpenMPI's own allocations are not ours.
const std::string kMpirunArgs = "mpirun --allow-run-as-root --oversubscribe";
const std::string kMpirun = "OMP_NUM_THREADS=1 ASAN_OPTIONS=detect_leaks=0 " + kMpirunArgs;

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

nlohmann::json summary(const fs::path& dir) { return nlohmann::json::parse(slurp(dir / "summary.json")); }

std::vector<double> dataset(const fs::path& file, const std::string& name) {
  aggflow::h5::File f(file.string(), aggflow::h5::File::Mode::ReadOnly);
  return f.open_dataset(name).read_double();
}

/// Whether mpirun works here (it does in CI); else the test is skipped with a warning.
bool mpirun_usable() {
#if defined(__SANITIZE_ADDRESS__)
  WARN("SKIPPED in the sanitizer build: MPI_Init of the (uninstrumented) OpenMPI under AddressSanitizer is not "
       "what this build checks; the default build runs this test");
  return false;
#endif
  auto probe = sh(kMpirunArgs + " -np 2 true");
  if (probe.code != 0) WARN("SKIPPED: mpirun is not usable here (" << probe.out << ")");
  return probe.code == 0;
}

/// `aggflow run ARGS` on `ranks` ranks (1: without mpirun) into `out`; requires exit 0.
void run_on(int ranks, const std::string& args, const fs::path& out) {
  const std::string cmd = (ranks == 1 ? std::string(AGGFLOW_CLI) : kMpirun + " -np " + std::to_string(ranks) + " " + AGGFLOW_CLI) +
                          " -q run " + args + " --out " + out.string();
  auto r = sh(cmd);
  INFO(cmd << "\n" << r.out);
  REQUIRE(r.code == 0);
}

}  // namespace

namespace {
/// Validation case `name` (configs/validation/NAME.yaml) on 1, 2 and 4 ranks: it passes on each and
/// the validation value of 2 and 4 ranks equals 1 rank's, exactly or (`exact` false: the value
/// divides by a sum over the lattice) within 1e-12.
void check_validation_across_ranks(const fs::path& d, const std::string& name, bool exact) {
  const std::string cfg = kSource + "/configs/validation/" + name + ".yaml";
  INFO(name);
  run_on(1, cfg, d / name / "1");
  const auto one = summary(d / name / "1");
  REQUIRE(one["validation"]["passed"] == true);
  for (int k : {2, 4}) {
    INFO(k << " ranks");
    const fs::path out = d / name / std::to_string(k);
    run_on(k, cfg, out);
    const auto s = summary(out);
    CHECK(s["validation"]["passed"] == true);
    const double a = one["validation"]["value"], b = s["validation"]["value"];
    CHECK(std::abs(a - b) <= 1e-12 * std::abs(a));
    if (exact) CHECK(a == b);
    CHECK(s["lbm"]["mpi"]["ranks"] == k);
    CHECK(s["lbm"]["lattice_steps"] == one["lbm"]["lattice_steps"]);
    CHECK(s["lbm"]["mpi"]["halo_bytes_per_step_per_rank"].get<double>() > 0);
    CHECK_FALSE(fs::exists(out / "checkpoint.rank-1.h5"));  // a finished run keeps no checkpoint
  }
}
}  // namespace

TEST_CASE("summary.json names the MPI ranks at the top level: 1 without mpirun and 2 under mpirun -np 2", "[lbm][mpi]") {
  if (!mpirun_usable()) return;
  const fs::path d = aggflow::test::unique_temp_dir("mpi-ranks-key");
  const std::string cfg = kSource + "/configs/validation/taylor-green-32.yaml";
  run_on(1, cfg, d / "1");
  run_on(2, cfg, d / "2");
  const auto one = summary(d / "1"), two = summary(d / "2");
  REQUIRE(one.contains("ranks"));
  REQUIRE(two.contains("ranks"));
  CHECK(one["ranks"] == 1);
  CHECK(two["ranks"] == 2);
  CHECK(two["ranks"] == two["lbm"]["mpi"]["ranks"]);
}

TEST_CASE("lbm under mpirun: every lattice validation case on 2 and 4 ranks equals one rank's", "[lbm][mpi]") {
  if (!mpirun_usable()) return;
  const fs::path d = aggflow::test::unique_temp_dir("lbm-mpi-validation");
  // a maximum over the nodes is exact; the Taylor-Green rms sums over the lattice
  for (const char* c : {"couette", "couette-stress", "poiseuille"}) check_validation_across_ranks(d, c, true);
  for (const char* c : {"taylor-green-16", "taylor-green-32"}) check_validation_across_ranks(d, c, false);
}

TEST_CASE("lbm_ibm under mpirun: every coupling validation case on 2 and 4 ranks equals one rank's", "[ibm][mpi]") {
  if (!mpirun_usable()) return;
  const fs::path d = aggflow::test::unique_temp_dir("ibm-mpi-validation");
  // the drag factor divides by the mean fluid velocity, a sum over the lattice (round-off); the
  // torque, spin and advection come from the replicated particles (exact)
  for (const char* c : {"ibm-drag-chi025", "ibm-drag-chi050"}) check_validation_across_ranks(d, c, false);
  for (const char* c : {"ibm-torque", "ibm-spin", "ibm-advection"}) check_validation_across_ranks(d, c, true);
}

TEST_CASE("lbm_ibm under mpirun: the reduced aggregate run on 2 and 4 ranks is one rank's, bit for bit", "[ibm][mpi]") {
  if (!mpirun_usable()) return;
  const fs::path d = aggflow::test::unique_temp_dir("lbm-ibm-mpi");
  // 72 rows along y, slabs sized by the nodes and the markers (the aggregate's slabs are thinner);
  // markers' stencils straddle the slab faces
  const std::string args = kSource + "/configs/lbm-ibm-aggregate-reduced.yaml --set run.duration_strain=0.002 "
                                     "--set run.sample_interval_strain=0.0005 --set flow.field_interval=100";
  run_on(1, args, d / "1");
  const std::string ds[] = {"fields/step_000000100/velocity", "fields/step_000000100/density"};
  for (int k : {2, 4}) {
    INFO(k << " ranks");
    const fs::path out = d / std::to_string(k);
    run_on(k, args, out);
    CHECK(slurp(d / "1" / "timeseries.csv") == slurp(out / "timeseries.csv"));
    CHECK(dataset(d / "1" / "trajectory.h5", "particles/aggregate/position/value") ==
          dataset(out / "trajectory.h5", "particles/aggregate/position/value"));
    for (const auto& name : ds) {
      INFO(name);
      CHECK(dataset(d / "1" / "fluid.h5", name) == dataset(out / "fluid.h5", name));
    }
    CHECK(dataset(d / "1" / "fluid-perturbation.h5", "fields/step_000000100/perturbation") ==
          dataset(out / "fluid-perturbation.h5", "fields/step_000000100/perturbation"));
    const auto s = summary(out);
    CHECK(s["df_final"] == summary(d / "1")["df_final"]);
    const std::vector<int> rows = s["lbm"]["mpi"]["slab_rows"];
    REQUIRE(rows.size() == static_cast<std::size_t>(k));
    // the two slabs through the aggregate (at the centre) are thinner than even ones; the model
    // tools/bench/ibm_ownership.py gives the same rows (tests/slab_model)
    if (k == 4) CHECK(rows == std::vector<int>{27, 8, 9, 28});
  }
  // The markers per rank: more even with the slabs sized by them than with even slabs.
  run_on(4, args + " --set flow.slab_marker_cost=0", d / "even");
  auto spread = [](const nlohmann::json& s) {
    const std::vector<double> m = s["ibm"]["mpi"]["markers_mean"];
    return *std::max_element(m.begin(), m.end()) / *std::min_element(m.begin(), m.end());
  };
  const std::vector<int> even_rows = summary(d / "even")["lbm"]["mpi"]["slab_rows"];
  CHECK(even_rows == std::vector<int>{18, 18, 18, 18});
  CHECK(spread(summary(d / "4")) < 0.5 * spread(summary(d / "even")));
  CHECK(slurp(d / "1" / "timeseries.csv") == slurp(d / "even" / "timeseries.csv"));
  CHECK(summary(d / "1")["ibm"].contains("marker_cost_nodes_measured"));
  // an uneven split given in the config, and one that does not fit
  run_on(2, args + " --set flow.slab_rows=[30,42]", d / "uneven");
  CHECK(slurp(d / "1" / "timeseries.csv") == slurp(d / "uneven" / "timeseries.csv"));
  auto bad = sh(kMpirun + " -np 2 " + AGGFLOW_CLI + " -q run " + args + " --set flow.slab_rows=[30,40] --out " +
                (d / "bad").string());
  CHECK(bad.code != 0);
  CHECK_THAT(bad.out, Contains("flow.slab_rows sums to 70; the lattice has ny = 72 rows"));
}

TEST_CASE("lbm, lbm_ibm under mpirun: the in-place sweep gives the two-lattice sweep's outputs bit for bit on 1 and 2 ranks",
          "[lbm][ibm][mpi]") {
  if (!mpirun_usable()) return;
  const fs::path d = aggflow::test::unique_temp_dir("lbm-streaming-mpi");
  // Taylor-Green 32^2 (130 lattice steps): fields after an odd and an even number of steps, the
  // in-place sweep's two layouts
  const std::string tg = kSource + "/configs/validation/taylor-green-32.yaml --set flow.field_interval=25";
  run_on(1, tg + " --set flow.streaming=two_lattice", d / "tg-two");
  const auto ref = summary(d / "tg-two");
  REQUIRE(ref["lbm"]["streaming"] == "two_lattice");
  for (int k : {1, 2}) {
    INFO("Taylor-Green, streaming aa, " << k << " rank(s)");
    const fs::path out = d / ("tg-aa-" + std::to_string(k));
    run_on(k, tg + " --set flow.streaming=aa", out);
    const auto s = summary(out);
    CHECK(s["lbm"]["streaming"] == "aa");
    CHECK(s["validation"]["passed"] == true);
    const double a = ref["validation"]["value"], b = s["validation"]["value"];
    if (k == 1) CHECK(a == b);
    CHECK(std::abs(a - b) <= 1e-12 * std::abs(a));  // 2 ranks: the rms sums over the ranks
    for (const char* step : {"step_000000025", "step_000000050", "step_000000125"})
      for (const char* q : {"velocity", "density"}) {
        const std::string name = std::string("fields/") + step + "/" + q;
        INFO(name);
        CHECK(dataset(d / "tg-two" / "fluid.h5", name) == dataset(out / "fluid.h5", name));
      }
  }
  // the reduced LBM+IBM aggregate run: markers, forces, particle motion and fields
  const std::string ibm = kSource + "/configs/lbm-ibm-aggregate-reduced.yaml --set run.duration_strain=0.002 "
                                    "--set run.sample_interval_strain=0.0005 --set flow.field_interval=33";
  run_on(1, ibm + " --set flow.streaming=two_lattice", d / "ibm-two");
  for (int k : {1, 2}) {
    INFO("lbm_ibm, streaming aa, " << k << " rank(s)");
    const fs::path out = d / ("ibm-aa-" + std::to_string(k));
    run_on(k, ibm + " --set flow.streaming=aa", out);
    CHECK(slurp(d / "ibm-two" / "timeseries.csv") == slurp(out / "timeseries.csv"));
    CHECK(dataset(d / "ibm-two" / "trajectory.h5", "particles/aggregate/position/value") ==
          dataset(out / "trajectory.h5", "particles/aggregate/position/value"));
    for (const char* step : {"step_000000033", "step_000000066"}) {
      const std::string name = std::string("fields/") + step + "/velocity";
      INFO(name);
      CHECK(dataset(d / "ibm-two" / "fluid.h5", name) == dataset(out / "fluid.h5", name));
    }
    CHECK(summary(out)["df_final"] == summary(d / "ibm-two")["df_final"]);
  }
}

// Hidden from the discovery and run alone (tests/CMakeLists.txt, RUN_SERIAL): mpirun kills ranks
// that are slow to end after its SIGTERM, and beside other tests on two cores they were.
TEST_CASE("lbm_ibm under mpirun: a run stopped on 2 ranks resumes on 2 to one rank's outputs, other rank counts are refused",
          "[ibm][mpi][resume][.mpi-serial]") {
  if (!mpirun_usable()) return;
  const fs::path d = aggflow::test::unique_temp_dir("lbm-ibm-mpi-resume");
  const std::string args = kSource + "/configs/lbm-ibm-aggregate-reduced.yaml --set run.duration_strain=0.012 "
                                     "--set run.sample_interval_strain=0.0005 --set flow.field_interval=100 "
                                     "--set flow.resolution=2";
  run_on(1, args, d / "whole");
  // SIGTERM to mpirun reaches both ranks; they agree on the step, each writes its checkpoint, exit 130.
  // mpirun kills ranks still alive 1 s after the signal: the checkpoints must be written by then.
  // Rp = 2 dx (48^3 nodes) and a field frame every 100 lattice steps keep rank 0's at about 18 MB;
  // the config's Rp = 3 dx gives 60-80 MB, which a loaded machine does not write within that second.
  const fs::path out = d / "stopped";
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open("/dev/null", O_WRONLY);
    dup2(fd, 1);
    dup2(fd, 2);
    setenv("OMP_NUM_THREADS", "1", 1);
    setenv("ASAN_OPTIONS", "detect_leaks=0", 1);
    // mpirun itself is the child: the signal goes to it, and it forwards it to the ranks
    const std::string cmd = "exec " + kMpirunArgs + " -np 2 " + AGGFLOW_CLI +
                            " -q run " + args + " --out " + out.string();
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // past the warm-up, into the run: a few rows of Df(t) written (mpirun kills ranks that take long
  // to end after its SIGTERM, and the warm-up is one long first step)
  const auto rows = [&] {
    const std::string t = slurp(out / "timeseries.csv");
    return std::count(t.begin(), t.end(), '\n');
  };
  const auto t0 = std::chrono::steady_clock::now();
  while (rows() < 4 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, SIGTERM);
  int st = 0;
  waitpid(pid, &st, 0);
  REQUIRE(fs::exists(out / "checkpoint.h5"));
  REQUIRE(fs::exists(out / "checkpoint.rank-1.h5"));
  CHECK(summary(out)["status"] == "interrupted");
  // one rank cannot continue a lattice split in two
  auto one = cli("resume " + out.string() + " -q");
  CHECK(one.code == 2);
  CHECK_THAT(one.out, Contains("resume on the same number of ranks"));
  auto r = sh(kMpirun + " -np 2 " + AGGFLOW_CLI + " -q resume " + out.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(slurp(d / "whole" / "timeseries.csv") == slurp(out / "timeseries.csv"));
  CHECK(dataset(d / "whole" / "trajectory.h5", "particles/aggregate/position/value") ==
        dataset(out / "trajectory.h5", "particles/aggregate/position/value"));
  CHECK(dataset(d / "whole" / "fluid.h5", "fields/step_000000100/velocity") ==
        dataset(out / "fluid.h5", "fields/step_000000100/velocity"));
  CHECK(summary(out)["checkpoint"]["resumed_at_step"].is_number_integer());
  CHECK_FALSE(fs::exists(out / "checkpoint.h5"));
  CHECK_FALSE(fs::exists(out / "checkpoint.rank-1.h5"));
}

TEST_CASE("lbm_ibm under mpirun: particles carried across slab faces keep one rank's forces, bit for bit, on 2 and 4 ranks",
          "[ibm][mpi]") {
  if (!mpirun_usable()) return;
  const fs::path d = aggflow::test::unique_temp_dir("lbm-ibm-mpi-crossing");
  // Three spheres (Rp = 2 dx) in a periodic 16^3 box, carried along y by a body force on the fluid
  // (about 3.6 dx in 300 lattice steps). Slab faces at y = 0 (2 ranks), y = -2, 0, 2 um (4 ranks) and
  // y = -3, 0, 0.5 um with rows [2, 6, 1, 7] (a slab of one row: stencils reach two ranks away);
  // sphere 0 starts below y = 0, sphere 1 below 0.5 and 2 um, sphere 2 near the periodic face at 4 um.
  // Two forcing passes, two DEM steps per lattice step and a warm-up of 40 lattice steps: every
  // exchange, the hand-back and the warm-up's reactions run.
  {
    std::ofstream csv(d / "spheres.csv");
    csv << "x,y,z\n-2.0e-6,-0.8e-6,-1.5e-6\n1.5e-6,0.3e-6,1.0e-6\n-0.5e-6,2.6e-6,2.2e-6\n";
    std::ofstream cfg(d / "crossing.yaml");
    cfg << "description: spheres carried across the slab faces\n"
           "particles: {radius_m: 1.0e-6}\n"
           "fluid: {viscosity_Pa_s: 1.0e-3, density_kg_m3: 1000, shear_rate_1_s: 265.259}\n"
           "aggregate: {type: from_file, path: spheres.csv, center: false}\n"
           "flow: {type: lbm_ibm, nx: 16, ny: 16, nz: 16, resolution: 2, tau: 1.0, boundary: periodic, initial: rest,\n"
           "       body_force_N_m3: [0, 2.304e7, 0], forcing_iterations: 2, warmup_viscous_times: 0.1}\n"
           "interactions: []\n"
           "integrator: {type: semi_implicit}\n"
           "run: {threads: 1, dt_s: 2.0833333333333333e-08, duration_s: 1.25e-05, sample_interval_strain: 0.0003}\n";
  }
  const std::string args = (d / "crossing.yaml").string();
  run_on(1, args, d / "1");
  const auto one = summary(d / "1");
  REQUIRE(one["status"] == "completed");
  const auto y = dataset(d / "1" / "trajectory.h5", "particles/aggregate/position/value");
  REQUIRE(y.size() >= 2 * 9);
  const std::size_t last = y.size() - 9;
  INFO("y from " << y[1] << ", " << y[4] << ", " << y[7] << " to " << y[last + 1] << ", " << y[last + 4] << ", "
                 << y[last + 7]);
  // positions in nm
  CHECK(y[1] < 0.0);  // crosses y = 0
  CHECK(y[last + 1] > 0.0);
  CHECK(y[4] < 500.0);  // crosses y = 0.5 um and 2 um
  CHECK(y[last + 4] > 2000.0);
  CHECK(y[last + 7] > 4000.0);  // crosses the periodic face
  const auto& ref = one["ibm"]["particles"];
  REQUIRE(ref.size() == 3);
  for (const auto& [k, rows] : {std::pair{2, std::string()}, std::pair{4, std::string()},
                                std::pair{4, std::string(" --set flow.slab_rows=[2,6,1,7]")}}) {
    INFO(k << " ranks" << rows);
    const fs::path out = d / (std::to_string(k) + (rows.empty() ? "" : "-uneven"));
    run_on(k, args + rows, out);
    const auto s = summary(out);
    CHECK(slurp(d / "1" / "timeseries.csv") == slurp(out / "timeseries.csv"));
    CHECK(y == dataset(out / "trajectory.h5", "particles/aggregate/position/value"));
    CHECK(dataset(d / "1" / "trajectory.h5", "particles/aggregate/velocity/value") ==
          dataset(out / "trajectory.h5", "particles/aggregate/velocity/value"));
    for (std::size_t p = 0; p < 3; ++p) {
      INFO("particle " << p);
      CHECK(s["ibm"]["particles"][p]["force_N"] == ref[p]["force_N"]);
      CHECK(s["ibm"]["particles"][p]["torque_N_m"] == ref[p]["torque_N_m"]);
    }
    CHECK(s["ibm"]["max_marker_slip_lattice"] == one["ibm"]["max_marker_slip_lattice"]);
    CHECK(s["ibm"]["warmup"] == one["ibm"]["warmup"]);
    // each rank works on its own markers only: fewer than all, together at least all
    const double total = one["ibm"]["markers_total"].get<double>();
    double sum = 0;
    for (const auto& m : s["ibm"]["mpi"]["markers_mean"]) {
      CHECK(m.get<double>() < total);
      sum += m.get<double>();
    }
    CHECK(sum >= total);
  }
}
