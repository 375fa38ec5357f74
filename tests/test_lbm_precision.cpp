// Single precision stored as the deviation from the rest weights matches double at lattice velocity
// 1e-5; naive single precision (storing f itself) does not (docs/lbm.md).
#include "modules/flow/lbm/solver.hpp"
#include "modules/flow/lbm/validation.hpp"
#include "tests/lbm_taylor_green_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace aggflow::lbm;

namespace {
std::vector<double> couette_profile(Precision prec, double U, int steps) {
  SolverSpec sp;
  sp.grid = {4, 4, 16};
  sp.collision = "eggels_somers";
  sp.precision = prec;
  sp.relax.omega = 1.0 / 0.8;
  sp.boundary.kind = "walls";
  sp.boundary.wall_bottom = {-U, 0, 0};
  sp.boundary.wall_top = {U, 0, 0};
  sp.threads = 1;
  auto s = make_solver(sp);
  s->initialize([](int, int, int) { return NodeState{}; });
  for (int k = 0; k < steps; ++k) s->step();
  Region r;
  r.hi = {4, 4, 16};
  std::vector<double> rho, u;
  s->fields(r, rho, u);
  return u;
}
double max_rel_diff(const std::vector<double>& a, const std::vector<double>& b, double scale) {
  double e = 0;
  for (std::size_t i = 0; i < a.size(); ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return e / scale;
}
}  // namespace

TEST_CASE("lbm: single precision with deviation storage matches double at u ~ 1e-5", "[lbm]") {
  const double U = 1e-5;
  const int steps = 1500;  // start-up of the Couette flow, half a diffusion time
  auto d = couette_profile(Precision::Double, U, steps);
  auto s = couette_profile(Precision::Single, U, steps);
  auto n = couette_profile(Precision::SingleNaive, U, steps);
  const double e_dev = max_rel_diff(d, s, U), e_naive = max_rel_diff(d, n, U);
  INFO("deviation storage: " << e_dev << ", naive single: " << e_naive);
  CHECK(e_dev < 1e-4);
  CHECK(e_naive > 1e-2);
}

TEST_CASE("lbm: single precision Taylor-Green at u = 1e-5 keeps the decay rate", "[lbm]") {
  // covered by the double test's helper in spirit; here only the lattice totals are compared
  SolverSpec sp;
  sp.grid = {16, 16, 2};
  sp.relax.omega = 1.0 / 0.8;
  sp.threads = 1;
  sp.precision = Precision::Single;
  auto s = make_solver(sp);
  s->initialize([](int x, int y, int) { return taylor_green_state(x, y, 16, 16, 1e-5, 0.1); });
  const double a0 = rms_velocity(*s);
  for (int k = 0; k < 100; ++k) s->step();
  const double k2 = std::pow(2 * 3.141592653589793 / 16, 2);
  const double expect = a0 * std::exp(-2 * 0.1 * k2 * 100);
  CHECK(std::abs(rms_velocity(*s) / expect - 1) < 5e-3);
}

namespace {
/// Decay rate over 2 nu k^2 (eggels_somers, the default operator).
double tg_rate(Precision prec, int n, double tau, double U0) {
  return 1.0 + aggflow::lbm::test::tg_rate_error(n, "eggels_somers", tau, prec, U0);
}
}  // namespace

TEST_CASE("lbm: half precision: Couette and Taylor-Green against double (table of docs/lbm.md)", "[lbm][.half_table]") {
  std::printf("| case | double | single | half |\n|---|---|---|---|\n");
  for (double U : {1e-5, 1e-3}) {
    auto d = couette_profile(Precision::Double, U, 1500);
    std::printf("| Couette start-up, U = %g: max |u - u_double| / U | 0 | %.2g | %.2g |\n", U,
                max_rel_diff(d, couette_profile(Precision::Single, U, 1500), U),
                max_rel_diff(d, couette_profile(Precision::Half, U, 1500), U));
  }
  for (int n : {16, 32, 64})
    for (double U0 : {1e-5, 1e-3})
      for (double tau : {0.8, 0.51}) {
        if (tau < 0.6 && n > 32) continue;
        std::printf("| Taylor-Green %d^2, tau %g, u0 = %g: rate / 2 nu k^2 - 1 | %.2e | %.2e | %.2e |\n", n, tau, U0,
                    tg_rate(Precision::Double, n, tau, U0) - 1, tg_rate(Precision::Single, n, tau, U0) - 1,
                    tg_rate(Precision::Half, n, tau, U0) - 1);
      }
}

TEST_CASE("lbm: half precision keeps the Taylor-Green decay and stalls a Couette start-up by per mille", "[lbm]") {
  // 11 significant bits per deviation (scaled binary16): the decay rate as double to 1e-3 (measured
  // 1.8e-4 and 4e-5 from double at 32^2), but a start-up from rest stalls short of the steady profile
  // (measured 4e-3 of U after 1500 steps, single 2.6e-6; docs/lbm.md "Precision")
  for (double U0 : {1e-5, 1e-3})
    CHECK(tg_rate(Precision::Half, 32, 0.8, U0) == Approx(tg_rate(Precision::Double, 32, 0.8, U0)).epsilon(1e-3));
  const double U = 1e-3;
  auto d = couette_profile(Precision::Double, U, 1500);
  const double e_half = max_rel_diff(d, couette_profile(Precision::Half, U, 1500), U);
  const double e_single = max_rel_diff(d, couette_profile(Precision::Single, U, 1500), U);
  INFO("Couette start-up: half " << e_half << ", single " << e_single);
  CHECK(e_half < 1e-2);
  CHECK(e_half > 100 * e_single);
  // and half the memory of single
  SolverSpec sp;
  sp.grid = {8, 8, 8};
  sp.precision = Precision::Half;
  const auto h = make_solver(sp);
  sp.precision = Precision::Single;
  CHECK(2 * h->bytes() == make_solver(sp)->bytes());
}
