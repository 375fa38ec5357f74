#pragma once
// Helpers of the immersed-boundary tests: build an `lbm_ibm` FlowModel directly from parameters and
// step it with (or without) the semi-implicit update (docs/integrators.md) in the loop, in the order
// of the step contract (docs/design.md): begin_step, forces, update, end_step.
#include "agg_test_support.hpp"
#include "modules/flow/lbm/ibm/lbm_ibm_flow.hpp"
#include "modules/flow/lbm/ibm/roma_kernel.hpp"
#include "modules/flow/lbm/ibm/validation_cases.hpp"
#include "modules/integrators/semi_implicit.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

namespace aggflow::test_ibm {

using namespace aggflow;
using namespace aggflow::lbm;
using namespace aggflow::lbm::ibm;

inline Params ibm_params(const std::vector<std::pair<std::string, ParamValue>>& set) {
  ParamDecl d;
  LbmIbmFlow::declare(d);
  return aggtest::make_params(d, set, "flow");
}

/// SI lattice step of a run with Rp = 1 um, nu = 1e-6 m^2/s at resolution res (nodes per Rp) and tau.
inline double lattice_dt(double res, double tau) {
  const double dx = 1e-6 / res;
  return (tau - 0.5) * dx * dx / (3.0 * 1e-6);
}
/// SI force density of a lattice force density g at that resolution and tau (rho = 1000).
inline double force_density_si(double g, double res, double tau) {
  const double dx = 1e-6 / res, dt = lattice_dt(res, tau);
  return g * 1000.0 * dx / (dt * dt);
}

/// The semi-implicit integrator whose velocity forecast the coupling asks for.
inline const Integrator& semi_implicit() {
  static const modules::SemiImplicit integ = [] {
    ParamDecl d;
    modules::SemiImplicit::declare(d);
    return modules::SemiImplicit(aggtest::make_params(d, {}, "integrator"), Scene{});
  }();
  return integ;
}

inline Scene ibm_scene(double gdot, double dt_dem = 0.0) {
  Scene s;
  s.integrator = &semi_implicit();
  s.physics.shear_rate = gdot;
  s.dt = dt_dem;
  s.threads = 1;
  return s;
}

/// Advance one DEM step: the flow's forces (and `extra`, e.g. a test's pair force), then the
/// semi-implicit update (study position rule).
inline void dem_step(FlowModel& f, ParticleState& s, Clock& c, bool integrate,
                     const std::function<void(const ParticleState&, ForceAccumulator&)>& extra = {}) {
  ForceAccumulator acc;
  acc.reset(s.size());
  f.begin_step(s, c);
  f.add_forces(s, acc, c);
  if (extra) extra(s, acc);
  if (integrate)
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double mt = (s.mass[i] - acc.alpha[i]) / c.dt;
      const Eigen::Vector3d v0 = s.v[i];
      const Eigen::Vector3d v1 = (mt * v0 + acc.gamma[i]) / (mt - acc.beta[i]);
      s.v[i] = v1;
      s.x[i] += c.dt * (1.5 * v1 - 0.5 * v0);
      const double jt = (s.inertia[i] - acc.alpha_rot[i]) / c.dt;
      s.omega[i] = (jt * s.omega[i] + acc.gamma_rot[i]) / (jt - acc.beta_rot[i]);
    }
  ++c.step;
  c.time += c.dt;
  f.end_step(s, c);
}

}  // namespace aggflow::test_ibm
