#pragma once
// The Taylor-Green decay-rate measurement shared by the lattice tests (docs/lbm.md).
#include "modules/flow/lbm/lattice_registry.hpp"
#include "modules/flow/lbm/solver.hpp"
#include "modules/flow/lbm/validation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace aggflow::lbm::test {

/// Relative error of the measured decay rate of a Taylor-Green vortex against 2 nu k^2 at resolution
/// n (n x n x 2 periodic box), over one e-folding time after a short transient.
inline double tg_rate_error(int n, const std::string& op, double tau, Precision prec = Precision::Double,
                            double U0 = 1e-3) {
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
  const int T = static_cast<int>(std::ceil(1.0 / rate));
  DecayFit fit;
  for (int t = 0; t <= T; ++t) {
    if (t >= T / 10 && t % std::max(1, T / 20) == 0) fit.add(t, rms_velocity(*s));
    s->step();
  }
  return (fit.rate() - rate) / rate;
}

}  // namespace aggflow::lbm::test
