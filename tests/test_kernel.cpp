// `aggflow kernel` (docs/breakage-kernel.md): bad campaign files refused at FILE:LINE:COLUMN before
// anything runs, and a tiny campaign killed with SIGKILL and resumed ending with kernel files byte
// for byte those of an uninterrupted one.
#include "shell.hpp"

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <set>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {
using aggflow::test::cli;

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

fs::path campaign_file(const std::string& name, const std::string& body) {
  const fs::path d = fs::path(AGGFLOW_BINARY_DIR) / "test-out" / "kernel" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "kernel.yaml") << body;
  return d;
}

const std::string kMaterial = "material: {fn_max_N: 1.0e-9, ft_max_N: 1.0e-11}\n";
// Two shear rates, one where N = 20 stays whole over strain 2 (F*n = 0.88) and one where it breaks
// within it (F*n = 0.044).
const std::string kTiny = kMaterial + "sizes: [20]\nshear_rates_1_s: [3000, 60000]\nrealisations: 3\ncap_strain: 2\n";

std::size_t finished_runs(const fs::path& out) {
  std::size_t n = 0;
  std::error_code ec;
  if (!fs::is_directory(out / "cases", ec)) return 0;
  for (const auto& e : fs::directory_iterator(out / "cases"))
    if (fs::exists(e.path() / "summary.json")) ++n;
  return n;
}
}  // namespace

TEST_CASE("kernel: bad campaign files are refused at FILE:LINE:COLUMN before anything runs", "[kernel]") {
  struct Bad {
    std::string name, body, where, what;
  };
  const std::vector<Bad> bad = {
      {"empty-sizes", kMaterial + "sizes: []\nshear_rates_1_s: [100]\nrealisations: 4\ncap_strain: 2\n", ":2:8:", "non-empty list"},
      {"empty-shear", kMaterial + "sizes: [20]\nshear_rates_1_s: []\nrealisations: 4\ncap_strain: 2\n", ":3:18:", "non-empty list"},
      {"negative-G", kMaterial + "sizes: [20]\nshear_rates_1_s: [100, -5]\nrealisations: 4\ncap_strain: 2\n", ":3:24:",
       "positive number"},
      {"zero-G", kMaterial + "sizes: [20]\nshear_rates_1_s: {from: 0, to: 10, count: 3}\nrealisations: 4\ncap_strain: 2\n",
       ":3:25:", "positive number"},
      {"one-realisation", kMaterial + "sizes: [20]\nshear_rates_1_s: [100]\nrealisations: 1\ncap_strain: 2\n", ":4:15:",
       "integer >= 2"},
      {"unbuildable-size", kMaterial + "sizes: [20, 50]\nshear_rates_1_s: [100]\nrealisations: 4\ncap_strain: 2\ndf_target: 1.2\n",
       ":2:9:", "cannot build N = 20"},
      {"no-cap", kMaterial + "sizes: [20]\nshear_rates_1_s: [100]\nrealisations: 4\n", ":1:1:", "a cap is required"},
      {"unknown-key", kMaterial + "sizes: [20]\nshear_rate: [100]\nrealisations: 4\ncap_strain: 2\n", ":3:1:", "unknown key"},
      {"bad-flow", kMaterial + "flow: lbm\nsizes: [20]\nshear_rates_1_s: [100]\nrealisations: 4\ncap_strain: 2\n", ":2:7:",
       "free_draining or rpy"},
      {"repeated-size", kMaterial + "sizes: [20, 20]\nshear_rates_1_s: [100]\nrealisations: 4\ncap_strain: 2\n", ":2:8:",
       "the same case"},
      {"rates-alike", kMaterial + "sizes: [20]\nshear_rates_1_s: [100, 100.00000001]\nrealisations: 4\ncap_strain: 2\n",
       ":3:18:", "the same case"},
      {"size-one-realisation",
       kMaterial + "sizes: [20, {n: 30, realisations: 1}]\nshear_rates_1_s: [100]\nrealisations: 4\ncap_strain: 2\n",
       ":2:35:", "integer >= 2"},
      {"size-without-n", kMaterial + "sizes: [{realisations: 3}]\nshear_rates_1_s: [100]\nrealisations: 4\ncap_strain: 2\n",
       ":2:9:", "needs `n:`"},
      {"size-unknown-key",
       kMaterial + "sizes: [{n: 20, shear_rates: [5]}]\nshear_rates_1_s: [100]\nrealisations: 4\ncap_strain: 2\n", ":2:17:",
       "unknown key 'shear_rates'"},
      {"size-negative-G",
       kMaterial + "sizes: [{n: 20, shear_rates_1_s: [5, -1]}]\nshear_rates_1_s: [100]\nrealisations: 4\ncap_strain: 2\n",
       ":2:38:", "positive number"},
  };
  for (const auto& b : bad) {
    INFO(b.name);
    const fs::path d = campaign_file(b.name, b.body);
    const auto r = cli("kernel " + (d / "kernel.yaml").string() + " --out " + (d / "out").string());
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK_THAT(r.out, Contains((d / "kernel.yaml").string() + b.where));
    CHECK_THAT(r.out, Contains(b.what));
    CHECK_FALSE(fs::exists(d / "out"));
  }
}

TEST_CASE("kernel: a size given as a mapping has its own realisations and shear rates", "[kernel]") {
  const fs::path d = campaign_file("per-size", kMaterial +
                                                   "sizes: [20, {n: 30, realisations: 2}, {n: 40, shear_rates_1_s: [50, 70, 90]}]\n"
                                                   "shear_rates_1_s: [100, 200]\nrealisations: 3\ncap_strain: 2\n");
  const auto r = cli("kernel " + (d / "kernel.yaml").string() + " --dry-run");
  INFO(r.out);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  // N = 20: 2 G x 3; N = 30: 2 G x 2; N = 40: 3 G x 3
  REQUIRE(j["cases"].size() == 6 + 4 + 9);
  std::map<long long, std::set<double>> g;
  std::map<long long, int> runs;
  for (const auto& c : j["cases"]) g[c["N"].get<long long>()].insert(c["G_1_s"].get<double>()), ++runs[c["N"].get<long long>()];
  CHECK(g[20] == std::set<double>{100, 200});
  CHECK(g[30] == std::set<double>{100, 200});
  CHECK(g[40] == std::set<double>{50, 70, 90});
  CHECK(runs[30] == 4);
  CHECK(j["points"][1]["realisations"] == 2);
  CHECK(j["points"][2]["shear_rates_1_s"].size() == 3);
  // seeds stay distinct over the whole campaign
  std::set<long long> seeds;
  for (const auto& c : j["cases"]) seeds.insert(c["seed"].get<long long>());
  CHECK(seeds.size() == j["cases"].size());
}

TEST_CASE("kernel: a campaign killed with SIGKILL and resumed writes the same kernel files byte for byte", "[kernel]") {
  const fs::path d = campaign_file("kill", kTiny);
  const std::string file = (d / "kernel.yaml").string();
  const fs::path ref = d / "ref", out = d / "out";
  const auto whole = cli("kernel " + file + " --out " + ref.string() + " --jobs 2 -q");
  INFO(whole.out);
  REQUIRE(whole.code == 0);
  const std::string csv = slurp(ref / "kernel.csv"), js = slurp(ref / "kernel.json");
  // Both shear rates present, the low one all censored, the high one with breakups.
  CHECK_THAT(csv, Contains("\n20,8.37758041e-17,"));
  CHECK_THAT(csv, Contains(",3000,0.8841941283,0.008841941283,3,0,3,"));
  const auto high = csv.find(",60000,0.04420970641,0.0004420970641,3,");
  REQUIRE(high != std::string::npos);
  CHECK(csv.compare(high + 39, 2, "0,") != 0);  // breakups at F*n = 0.044
  CHECK_THAT(js, Contains("\"fragments_per_event\""));

  const std::string outs = out.string();
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    int fd = ::open("/dev/null", O_WRONLY);
    dup2(fd, 2);
    execl(AGGFLOW_CLI, AGGFLOW_CLI, "kernel", file.c_str(), "--out", outs.c_str(), "--jobs", "1", (char*)nullptr);
    _exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (finished_runs(out) < 2 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(300))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
  INFO("runs finished before the kill: " << finished_runs(out));
  REQUIRE(finished_runs(out) >= 2);
  REQUIRE(finished_runs(out) < 6);  // killed mid-way
  CHECK_FALSE(fs::exists(out / "kernel.csv"));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the orphaned run sees SIGTERM and stops

  const auto again = cli("kernel " + file + " --out " + outs + " --jobs 2");
  INFO(again.out);
  REQUIRE(again.code == 0);
  CHECK_THAT(again.out, Contains("already finished"));
  CHECK(slurp(out / "kernel.csv") == csv);
  CHECK(slurp(out / "kernel.json") == js);
}
