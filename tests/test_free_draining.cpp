// Free-draining drag (docs/flow.md) with the semi-implicit integrator (docs/integrators.md).
#include "modules/integrators/semi_implicit.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace aggflow;

namespace {
const char* kSingle = R"(
aggregate: {type: test_points, positions: [0, 0, 2.0e-6]}
interactions: []
observables: []
outputs: []
fluid: {shear_rate_1_s: 265.259}
run: {duration_s: 2.0e-5, dt_s: 1.0e-8}
)";
}

TEST_CASE("a free sphere is advected at gamma-dot z and spins at gamma-dot/2", "[free_draining]") {
  auto sim = test::make_sim(kSingle, "free-sphere");
  sim->run();
  const auto& s = sim->state();
  const double gd = 265.259, z = 2.0e-6;
  // Relaxation times m/(6 pi mu R) = 2.2e-7 s and J/(8 pi mu R^3) = 5e-8 s << 2e-5 s: terminal state.
  CHECK(s.v[0].x() == Approx(gd * z).epsilon(1e-9));
  CHECK(std::abs(s.v[0].y()) < 1e-15);
  CHECK(std::abs(s.v[0].z()) < 1e-15);
  CHECK(s.omega[0].y() == Approx(0.5 * gd).epsilon(1e-9));
  CHECK(std::abs(s.omega[0].x()) < 1e-12);
  CHECK(s.x[0].z() == Approx(z).epsilon(1e-12));  // no cross-stream drift
}

TEST_CASE("the velocity relaxes with the implicit Stokes time scale", "[free_draining]") {
  // v(t) for m dv/dt = -c (v - u), implicit Euler: v_n = u (1 - (a/(a+c))^n), a = m/dt.
  auto sim = test::make_sim(kSingle, "relax", {"run.duration_s=1e-7"});
  sim->run();
  const auto& s = sim->state();
  const double m = s.mass[0], c = 6 * std::numbers::pi * 1e-3 * 1e-6, a = m / 1e-8;
  const double u = 265.259 * 2e-6, expect = u * (1.0 - std::pow(a / (a + c), 10));
  CHECK(s.v[0].x() == Approx(expect).epsilon(1e-10));
}

TEST_CASE("the semi-implicit stability bound separates stable from unstable steps", "[integrators]") {
  using U = modules::SemiImplicit::PositionUpdate;
  const double m = 4.19e-15, c = 1.885e-8, k = 50.0;
  for (U u : {U::Study, U::Trapezoidal, U::Euler}) {
    double lo = 1e-12, hi = 1e-6;
    for (int it = 0; it < 100; ++it) {
      double mid = std::sqrt(lo * hi);
      (modules::SemiImplicit::amplification(u, m, c, k, mid) <= 1.0 ? lo : hi) = mid;
    }
    CHECK(modules::SemiImplicit::amplification(u, m, c, k, 0.9 * lo) <= 1.0);
    CHECK(modules::SemiImplicit::amplification(u, m, c, k, 1.1 * lo) > 1.0);
  }
  // Without inertia-free damping the symplectic-Euler bound is omega dt < 2 (docs/lbm.md).
  const double w = std::sqrt(k / m);
  CHECK(modules::SemiImplicit::amplification(U::Euler, m, 0.0, k, 1.9 / w) <= 1.0 + 1e-12);
  CHECK(modules::SemiImplicit::amplification(U::Euler, m, 0.0, k, 2.1 / w) > 1.0);
}

TEST_CASE("every particle relaxes to the flow velocity at its own position", "[free_draining]") {
  auto sim = test::make_sim(R"(
aggregate: {type: test_points, positions: [0,0,0, 5e-6,0,1e-6, -5e-6,0,-1e-6], velocities: [1e-3,0,0, 0,1e-3,0, 0,0,1e-3]}
interactions: []
observables: []
outputs: []
run: {duration_s: 1.0e-5, dt_s: 1.0e-8}
)", "momentum");
  sim->run();
  const auto& s = sim->state();
  for (std::size_t i = 0; i < s.size(); ++i) {
    CHECK(s.v[i].x() == Approx(265.259 * s.x[i].z()).epsilon(1e-9).margin(1e-18));
    CHECK(std::abs(s.v[i].y()) + std::abs(s.v[i].z()) < 1e-18);
  }
}
