// The `lbm` FlowModel: registration, bounds (tau, Mach) refused with the bound named, NaN detection,
// validation block, field output (HDF5 + XDMF).
#include "agg_test_support.hpp"
#include "aggflow/error.hpp"
#include "aggflow/hdf5.hpp"
#include "modules/flow/lbm/lbm_flow.hpp"
#include "modules/flow/lbm/register_lbm.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <string>

#include <unistd.h>
#include <fstream>
#include <sstream>

using namespace aggflow;
using namespace aggflow::lbm;

namespace {
Params make_params(const std::vector<std::pair<std::string, ParamValue>>& set) {
  ParamDecl d;
  LbmFlow::declare(d);
  return aggtest::make_params(d, set, "flow");
}

Scene make_scene(double dt, double gdot, const std::string& dir = "") {
  Scene s;
  s.physics.shear_rate = gdot;
  s.dt = dt;
  s.threads = 1;
  if (!dir.empty()) {
    s.out_dir = std::filesystem::temp_directory_path() / (dir + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(s.out_dir);
    std::filesystem::create_directories(s.out_dir);
  }
  return s;
}

std::string what_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const NumericalError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("lbm: registers as flow 'lbm' with declared parameters", "[lbm]") {
  Registries r;
  register_lbm(r);
  auto* info = r.flows.find("lbm");
  REQUIRE(info);
  CHECK(info->doc_page == "lbm.md");
  for (auto k : {"nx", "dx_m", "tau", "collision", "precision", "boundary", "tau_min", "mach_max", "field_interval",
                 "field_region", "validation"})
    CHECK(info->params.find(k) != nullptr);
  for (const auto& s : info->params.specs()) CHECK(!s.doc.empty());
}

TEST_CASE("lbm: tau below tau_min is refused naming the bound", "[lbm]") {
  // dx = 0.2 um, nu = 1e-6: tau = 0.5 + 3 nu dt / dx^2; dt = 1e-11 s gives tau = 0.50075
  auto p = make_params({{"nx", 4LL}, {"ny", 4LL}, {"nz", 8LL}});
  auto sc = make_scene(1e-11, 265.0);
  LbmFlow f(p, sc);
  auto msg = what_of([&] { f.setup(sc, ParticleState{}); });
  CHECK_THAT(msg, Catch::Contains("tau_min"));
}

TEST_CASE("lbm: Mach above mach_max is refused naming the bound", "[lbm]") {
  auto p = make_params({{"nx", 4LL}, {"ny", 4LL}, {"nz", 64LL}, {"tau", 1.0}});
  auto sc = make_scene(0.0, 5e7);  // walls at +-gamma-dot H / 2: far too fast
  LbmFlow f(p, sc);
  auto msg = what_of([&] { f.setup(sc, ParticleState{}); });
  CHECK_THAT(msg, Catch::Contains("mach_max"));
}

TEST_CASE("lbm: NaN in the populations stops the run with a NumericalError", "[lbm]") {
  auto p = make_params({{"nx", 4LL}, {"ny", 4LL}, {"nz", 8LL}, {"tau", 0.8}, {"check_interval", 5LL}});
  auto sc = make_scene(0.0, 265.0);
  LbmFlow f(p, sc);
  f.setup(sc, ParticleState{});
  f.solver().set_population(3, 17, std::nan(""));
  ForceAccumulator acc;
  Clock c;
  auto msg = what_of([&] {
    for (int k = 0; k < 10; ++k) f.begin_step(ParticleState{}, c);
  });
  CHECK_THAT(msg, Catch::Contains("NaN"));
  CHECK(f.solver().steps() == 5);  // stopped at the first check
}

TEST_CASE("lbm: FlowModel Couette validation block and units in the summary", "[lbm]") {
  auto p = make_params({{"nx", 3LL}, {"ny", 3LL}, {"nz", 16LL}, {"tau", 0.8}, {"initial", std::string("rest")},
                        {"validation", std::string("couette")}});
  auto sc = make_scene(0.0, 265.0);
  LbmFlow f(p, sc);
  f.setup(sc, ParticleState{});
  ForceAccumulator acc;
  Clock c;
  for (int k = 0; k < 12000; ++k) f.begin_step(ParticleState{}, c);
  nlohmann::json j;
  f.summary(j);
  INFO(j.dump(1));
  CHECK(j["validation"]["name"] == "couette");
  CHECK(j["validation"]["passed"] == true);
  CHECK(j["lbm"]["units"]["tau"].get<double>() == Approx(0.8));
  CHECK(j["lattice_updates"].get<double>() == Approx(3 * 3 * 16 * 12000.0));
  CHECK(j["mlups"].get<double>() > 0);
  CHECK(f.undisturbed_velocity({0, 0, 1e-6}).x() == Approx(265e-6));
}

TEST_CASE("lbm: sub-cycling advances the lattice every k-th DEM step", "[lbm]") {
  // tau = 0.8 at dx = 0.2 um, nu = 1e-6 gives dt = 4e-9 s: 4 DEM steps of 1e-9 s
  auto p = make_params({{"nx", 3LL}, {"ny", 3LL}, {"nz", 4LL}, {"tau", 0.8}});
  auto sc = make_scene(1e-9, 265.0);
  LbmFlow f(p, sc);
  f.setup(sc, ParticleState{});
  CHECK(f.units().substeps == 4);
  ForceAccumulator acc;
  Clock c;
  for (int k = 0; k < 9; ++k) f.begin_step(ParticleState{}, c);
  CHECK(f.solver().steps() == 3);
}

TEST_CASE("lbm: field output in HDF5 with an XDMF temporal collection, on a sub-region", "[lbm]") {
  auto p = make_params({{"nx", 6LL}, {"ny", 5LL}, {"nz", 8LL}, {"tau", 0.8}, {"field_interval", 10LL},
                        {"field_region", std::vector<double>{1, 0, 2, 5, 5, 6}}});
  auto sc = make_scene(0.0, 265.0, "aggflow_test_lbm_fields");
  LbmFlow f(p, sc);
  f.setup(sc, ParticleState{});
  f.open_files(false);
  ForceAccumulator acc;
  Clock c;
  for (int k = 0; k < 30; ++k) f.begin_step(ParticleState{}, c);
  f.finish();
  std::ifstream x(sc.out_dir / "fluid.xdmf");
  std::stringstream ss;
  ss << x.rdbuf();
  CHECK_THAT(ss.str(), Catch::Contains("CollectionType=\"Temporal\""));
  CHECK_THAT(ss.str(), Catch::Contains("fluid.h5:/fields/step_000000030/velocity"));
  h5::File h((sc.out_dir / "fluid.h5").string(), h5::File::Mode::ReadOnly);
  auto ds = h.open_dataset("fields/step_000000030/velocity");
  CHECK(ds.shape() == std::vector<std::uint64_t>{4, 5, 4, 3});
  auto v = ds.read_double();
  // shear profile u_x = gamma-dot z at node layer z = 2 (first of the region): z = (2.5 - 4) dx
  const double dx = f.units().dx;
  CHECK(v[0] == Approx(265.0 * (2.5 - 4) * dx).epsilon(1e-6));
}
