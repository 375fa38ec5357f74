// Generators: tunable_fractal and from_file (docs/aggregates.md).
#include "agg_test_support.hpp"
#include "aggflow/error.hpp"
#include "aggflow/registry.hpp"
#include "modules/builtin.hpp"
#include "modules/generators/generators.hpp"
#include "modules/observables/morphology.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <omp.h>

#include <fstream>

using namespace aggflow;
namespace gen = aggflow::generators;
namespace mo = aggflow::morphology;

namespace {
void write_text(const std::filesystem::path& p, const std::string& s) {
  std::ofstream(p) << s;
}
ParticleState run_generator(const Scene& scene, const std::vector<std::pair<std::string, ParamValue>>& given) {
  ParamDecl decl;
  gen::TunableFractal::declare(decl);
  gen::TunableFractal g(aggtest::make_params(decl, given), scene);
  return g.generate(scene);
}
}  // namespace

TEST_CASE("contact distance of the stand-in default interactions is the equilibrium gap", "[generators]") {
  aggtest::VdwBornModel m;
  Scene s = aggtest::make_scene(m);
  // docs/interactions.md (computed): equilibrium gap 0.482 nm at the reference constants.
  CHECK((s.contact_distance(1e-6, 1e-6) - 2e-6) == Approx(0.482e-9).margin(0.001e-9));
  aggtest::GapSpring g(1e-9);
  Scene s2 = aggtest::make_scene(g);
  CHECK(s2.contact_distance(1e-6, 1e-6) == Approx(2e-6 + 1e-9).epsilon(1e-12));
}

TEST_CASE("tunable_fractal never overlaps and every sphere touches another at the contact distance", "[generators]") {
  aggtest::GapSpring spring(1e-9);  // known zero crossing: contact distance 2 Rp + 1 nm
  Scene scene = aggtest::make_scene(spring);
  const double d = 2e-6 + 1e-9;
  for (long long seed : {1LL, 7LL, 12345LL}) {
    for (double df : {1.8, 2.3, 2.5}) {
      auto st = run_generator(scene, {{"seed", seed}, {"df_target", df}, {"n", 60LL}});
      REQUIRE(st.size() == 60);
      INFO("seed " << seed << ", Df target " << df);
      std::size_t lonely = 0, overlaps = 0;
      for (std::size_t i = 0; i < st.size(); ++i) {
        bool touches = false;
        for (std::size_t j = 0; j < st.size(); ++j) {
          if (i == j) continue;
          const double r = (st.x[i] - st.x[j]).norm();
          if (r < d * (1 - 1e-9)) ++overlaps;
          if (std::abs(r - d) <= 1e-9 * d) touches = true;
        }
        if (!touches) ++lonely;
      }
      CHECK(overlaps == 0);
      CHECK(lonely == 0);
      CHECK(st.centroid().norm() < 1e-18);  // centre of mass at the origin (z = 0 plane)
      CHECK(st.radius[0] == scene.physics.particle_radius);
      CHECK(st.mass[0] == Approx(scene.physics.particle_mass()));
      CHECK(mo::fractal_dimension(st.x, 1e-6) == Approx(df).margin(0.02));
    }
  }
}

TEST_CASE("tunable_fractal: same seed, same aggregate on 1 and 2 OpenMP threads", "[generators]") {
  const int saved = omp_get_max_threads();
  gen::FractalOptions o;
  o.n = 300;
  o.seed = 42;
  o.parallel_min_spheres = 0;  // force the parallel candidate evaluation from the first sphere
  omp_set_num_threads(1);
  auto a = gen::tunable_fractal(o, 1e-6, 2.00048e-6);
  omp_set_num_threads(2);
  auto b = gen::tunable_fractal(o, 1e-6, 2.00048e-6);
  omp_set_num_threads(saved);
  REQUIRE(a.x.size() == b.x.size());
  bool identical = true;
  for (std::size_t i = 0; i < a.x.size(); ++i) identical = identical && a.x[i] == b.x[i];
  CHECK(identical);
  CHECK(a.df == b.df);
  o.seed = 43;
  auto c = gen::tunable_fractal(o, 1e-6, 2.00048e-6);
  CHECK_FALSE(c.x[5] == a.x[5]);
}

TEST_CASE("the ten reference aggregates: N = 50, Df = 2.30 +- 0.01, and the shipped CSV files", "[generators]") {
  aggtest::VdwBornModel m;
  Scene scene = aggtest::make_scene(m);
  for (long long k = 1; k <= 10; ++k) {
    INFO("reference aggregate " << k);
    auto st = run_generator(scene, {{"reference", k}});
    REQUIRE(st.size() == 50);
    const double df = mo::fractal_dimension(st.x, 1e-6);
    CHECK(df == Approx(2.30).margin(0.01));
    // The data file is the same aggregate (written with 17 significant digits).
    const auto path = fmt::format("{}/configs/aggregates/aggregate-{:02d}.csv", AGGFLOW_SOURCE_DIR, k);
    auto file = gen::read_csv(path);
    REQUIRE(file.x.size() == 50);
    double worst = 0;
    for (std::size_t i = 0; i < 50; ++i) worst = std::max(worst, (file.x[i] - st.x[i]).norm());
    CHECK(worst < 1e-16);  // 1e-10 Rp: the same aggregate
    CHECK(mo::fractal_dimension(file.x, 1e-6) == Approx(2.30).margin(0.01));
  }
}

TEST_CASE("reference aggregates keep their shape when the contact distance changes", "[generators]") {
  // Grown at a fixed contact distance and scaled: a different equilibrium gap gives the same shape.
  aggtest::VdwBornModel m;
  Scene a = aggtest::make_scene(m);
  aggtest::GapSpring spring(2e-9);
  Scene b = aggtest::make_scene(spring);
  auto sa = run_generator(a, {{"reference", 4LL}});
  auto sb = run_generator(b, {{"reference", 4LL}});
  const double scale = b.contact_distance(1e-6, 1e-6) / a.contact_distance(1e-6, 1e-6);
  double worst = 0;
  for (std::size_t i = 0; i < 50; ++i) worst = std::max(worst, (sb.x[i] - scale * sa.x[i]).norm());
  CHECK(worst < 1e-16);
  CHECK(mo::fractal_dimension(sb.x, 1e-6) == Approx(2.30).margin(0.01));
}

TEST_CASE("tunable_fractal: a Df the growth cannot reach is refused before the run, at df_target", "[generators]") {
  aggtest::GapSpring spring(1e-9);
  Scene scene = aggtest::make_scene(spring);
  ParamDecl decl;
  gen::TunableFractal::declare(decl);
  {  // 200 spheres added one at a time end near 2.65, not 3
    gen::TunableFractal g(aggtest::make_params(decl, {{"n", 200LL}, {"df_target", 3.0}}), scene);
    try {
      g.generate(scene);
      FAIL("expected a ConfigError");
    } catch (const ConfigError& e) {
      CHECK_THAT(std::string(e.what()), Catch::Contains("test.yaml:1:1") && Catch::Contains("not df_target = 3") &&
                                            Catch::Contains("Df = 2.6"));
    }
  }
  {  // a loose target within reach, and the same miss accepted with a wider tolerance
    gen::TunableFractal g(aggtest::make_params(decl, {{"n", 200LL}, {"df_target", 1.9}}), scene);
    CHECK(g.generate(scene).size() == 200);
    gen::TunableFractal wide(aggtest::make_params(decl, {{"n", 200LL}, {"df_target", 3.0}, {"df_tolerance", 0.5}}), scene);
    CHECK(wide.generate(scene).size() == 200);
  }
}

TEST_CASE("tunable_fractal: reference conflicts and registration", "[generators]") {
  aggtest::GapSpring spring(1e-9);
  Scene scene = aggtest::make_scene(spring);
  ParamDecl decl;
  gen::TunableFractal::declare(decl);
  for (const char* name : {"n", "df_target", "candidates", "seed", "reference"}) CHECK(decl.find(name));
  try {
    gen::TunableFractal g(aggtest::make_params(decl, {{"reference", 3LL}, {"n", 100LL}}), scene);
    FAIL("expected a ConfigError");
  } catch (const ConfigError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("test.yaml:1:1") && Catch::Contains("reference = 3"));
  }
  Registries r;
  register_builtin_components(r);
  CHECK(r.generators.find("tunable_fractal"));
  CHECK(r.generators.find("from_file"));
}

TEST_CASE("from_file reads CSV with and without radii", "[generators]") {
  const auto dir = aggtest::temp_dir("from-file-csv");
  write_text(dir / "a.csv", "# two spheres\nx,y,z\n0,0,0\n2.0005e-6, 0, 0\n\n");
  write_text(dir / "b.csv", "x, y, z, r\n0,0,1e-6,1e-6\n3e-6,0,1e-6,2e-6\n");
  aggtest::GapSpring spring(1e-9);
  Scene scene = aggtest::make_scene(spring);
  ParamDecl decl;
  gen::FromFile::declare(decl);
  {
    gen::FromFile g(aggtest::make_params(decl, {{"path", (dir / "a.csv").string()}}), scene);
    auto st = g.generate(scene);
    REQUIRE(st.size() == 2);
    CHECK(st.x[0].x() == Approx(-1.00025e-6));
    CHECK(st.radius[1] == scene.physics.particle_radius);
  }
  {
    gen::FromFile g(aggtest::make_params(decl, {{"path", (dir / "b.csv").string()}, {"center", false}}), scene);
    auto st = g.generate(scene);
    REQUIRE(st.size() == 2);
    CHECK(st.x[1] == Eigen::Vector3d(3e-6, 0, 1e-6));
    CHECK(st.radius[1] == 2e-6);
  }
}

TEST_CASE("from_file: a relative path is relative to the config file that gives it", "[generators]") {
  const auto dir = aggtest::temp_dir("from-file-rel");
  write_text(dir / "run.yaml", "aggregate: {type: from_file, path: agg.csv}\n");
  write_text(dir / "agg.csv", "x,y,z\n0,0,0\n2.0005e-6,0,0\n");
  aggtest::GapSpring spring(1e-9);
  Scene scene = aggtest::make_scene(spring);
  ParamDecl decl;
  gen::FromFile::declare(decl);
  Params p = aggtest::make_params(decl);
  p.set("path", std::string("agg.csv"), ValueOrigin::Config, SourceMark{(dir / "run.yaml").string(), 1, 30});
  gen::FromFile g(p, scene);
  CHECK(g.generate(scene).size() == 2);
  // From --set: relative to the current directory, so this one is not found.
  p.set("path", std::string("agg.csv"), ValueOrigin::Override, SourceMark{"--set", 0, 0});
  gen::FromFile g2(p, scene);
  if (!std::filesystem::exists("agg.csv")) CHECK_THROWS_AS(g2.generate(scene), ConfigError);  // bad input: exit 2
  // No file in the mark (a config given as a string): the scene's config directory.
  p.set("path", std::string("agg.csv"), ValueOrigin::Config, SourceMark{"<string>", 1, 1});
  scene.config_dir = dir;
  gen::FromFile g3(p, scene);
  CHECK(g3.generate(scene).size() == 2);
}

TEST_CASE("from_file: malformed CSV names the file and line", "[generators]") {
  const auto dir = aggtest::temp_dir("from-file-bad");
  auto expect = [&](const std::string& name, const std::string& text, const std::string& where, const std::string& what) {
    write_text(dir / name, text);
    INFO(name);
    try {
      gen::read_csv((dir / name).string());
      FAIL("expected a ConfigError");
    } catch (const ConfigError& e) {
      CHECK_THAT(std::string(e.what()), Catch::Contains((dir / name).string() + ":" + where) && Catch::Contains(what));
    }
  };
  expect("short.csv", "x,y,z\n0,0,0\n1e-6,2e-6\n", "3:", "expected 3 values");
  expect("nan.csv", "x,y,z\n0,0,0\n# comment\n1e-6,abc,0\n", "4:", "('abc') is not a finite number");
  expect("header.csv", "x,y,w\n0,0,0\n", "1:", "unknown column 'w'");
  expect("noz.csv", "x,y\n0,0\n", "1:", "lacks column 'z'");
  expect("empty.csv", "", "1:", "empty file");
  expect("radius.csv", "x,y,z,r\n0,0,0,-1\n", "2:", "must be positive");
  CHECK_THROWS_AS(gen::read_csv((dir / "missing.csv").string()), IoError);
}
