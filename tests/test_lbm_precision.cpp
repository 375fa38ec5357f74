// Single precision stored as the deviation from the rest weights matches double at lattice velocity
// 1e-5; naive single precision (storing f itself) does not (docs/lbm.md).
#include "modules/flow/lbm/solver.hpp"
#include "modules/flow/lbm/validation.hpp"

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
