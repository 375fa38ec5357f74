// Taylor–Green vortex: decay rate 2 nu k^2 within 1 % at 32^2, second-order convergence (docs/lbm.md).
#include "modules/flow/lbm/lattice_registry.hpp"
#include "modules/flow/lbm/solver.hpp"
#include "modules/flow/lbm/validation.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace aggflow::lbm;

namespace {
/// Relative error of the measured decay rate at resolution n (n x n x 2 periodic box).
double tg_rate_error(int n, const std::string& op, double tau, Precision prec = Precision::Double, double U0 = 1e-3) {
  SolverSpec sp;
  sp.grid = {n, n, 2};
  sp.collision = op;
  sp.precision = prec;
  sp.relax.omega = 1.0 / tau;
  sp.relax.omega_minus = trt_omega_minus(sp.relax.omega, 0.25);
  sp.threads = 1;
  auto s = make_solver(sp);
  const double nu = (tau - 0.5) / 3.0, k = 2 * std::numbers::pi / n, rate = 2 * nu * k * k;
  s->initialize([&](int x, int y, int) { return taylor_green_state(x, y, n, n, U0, nu); });
  // sample over one e-folding time, after a short transient
  const int T = static_cast<int>(std::ceil(1.0 / rate));
  DecayFit fit;
  for (int t = 0; t <= T; ++t) {
    if (t >= T / 10 && t % std::max(1, T / 20) == 0) fit.add(t, rms_velocity(*s));
    s->step();
  }
  return (fit.rate() - rate) / rate;
}
}  // namespace

TEST_CASE("lbm: Taylor-Green decay rate within 1 % at 32^2 and second order", "[lbm]") {
  for (auto op : collision_names()) {
    const double e16 = tg_rate_error(16, op, 0.8), e32 = tg_rate_error(32, op, 0.8), e64 = tg_rate_error(64, op, 0.8);
    const double p1 = std::log2(std::abs(e16 / e32)), p2 = std::log2(std::abs(e32 / e64));
    INFO(op << ": errors " << e16 << " " << e32 << " " << e64 << ", orders " << p1 << " " << p2);
    CHECK(std::abs(e32) < 0.01);
    CHECK(p2 > 1.8);
    CHECK(p2 < 2.2);
  }
}
