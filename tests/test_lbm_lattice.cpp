// Lattice solver: conservation, force moment, Couette, Poiseuille (docs/lbm.md, "Validation").
#include "modules/flow/lbm/lattice_registry.hpp"
#include "modules/flow/lbm/solver.hpp"
#include "modules/flow/lbm/validation.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace aggflow::lbm;

namespace {
SolverSpec spec(int nx, int ny, int nz, const std::string& op, double tau, const std::string& boundary = "periodic") {
  SolverSpec s;
  s.grid = {nx, ny, nz};
  s.collision = op;
  s.relax.omega = 1.0 / tau;
  s.relax.omega_minus = trt_omega_minus(s.relax.omega, 3.0 / 16.0);
  s.boundary.kind = boundary;
  s.threads = 1;
  return s;
}
}  // namespace

TEST_CASE("lbm: periodic box conserves mass and momentum without force", "[lbm]") {
  for (auto op : collision_names()) {
    for (auto prec : {Precision::Double, Precision::Single}) {
      auto sp = spec(12, 10, 8, op, 0.7);
      sp.precision = prec;
      auto s = make_solver(sp);
      std::mt19937 rng(42);
      std::uniform_real_distribution<double> d(-1e-3, 1e-3);
      s->initialize([&](int, int, int) {
        NodeState n;
        n.rho = 1.0 + d(rng);
        n.u = {d(rng) + 1e-3, d(rng), d(rng)};
        return n;
      });
      auto t0 = s->totals();
      for (int k = 0; k < 200; ++k) s->step();
      auto t1 = s->totals();
      INFO(op << " " << to_string(prec));
      const double tol = prec == Precision::Double ? 1e-12 : 2e-6;
      CHECK(std::abs(t1.mass - t0.mass) / t0.mass < tol);
      for (int a = 0; a < 3; ++a) CHECK(std::abs(t1.momentum[a] - t0.momentum[a]) / t0.mass < tol);
    }
  }
}

TEST_CASE("lbm: a uniform body force adds exactly F per cell per step", "[lbm]") {
  for (auto op : collision_names()) {
    auto s = make_solver(spec(6, 5, 4, op, 0.9));
    const std::array<double, 3> F{1e-6, -2e-6, 3e-7};
    s->set_uniform_force(F);
    s->initialize([](int, int, int) { return NodeState{}; });
    const double n = static_cast<double>(s->grid().cells());
    auto t0 = s->totals();
    for (int k = 0; k < 10; ++k) s->step();
    auto t1 = s->totals();
    INFO(op);
    for (int a = 0; a < 3; ++a) CHECK(std::abs((t1.momentum[a] - t0.momentum[a]) / (10 * n) - F[a]) < 1e-12 * std::abs(F[a]) + 1e-20);
    // also through the per-cell field
    auto s2 = make_solver(spec(6, 5, 4, op, 0.9));
    double* fld = s2->force_field();
    const std::size_t nc = s2->grid().cells();
    for (std::size_t c = 0; c < nc; ++c)
      for (int a = 0; a < 3; ++a) fld[a * nc + c] = F[a];
    s2->initialize([](int, int, int) { return NodeState{}; });
    auto u0 = s2->totals();
    s2->step();
    auto u1 = s2->totals();
    for (int a = 0; a < 3; ++a) CHECK(std::abs((u1.momentum[a] - u0.momentum[a]) / n - F[a]) < 1e-12 * std::abs(F[a]) + 1e-20);
  }
}

TEST_CASE("lbm: Couette between moving walls is linear to round-off (half-way bounce-back)", "[lbm]") {
  const double U = 1e-3;
  for (auto op : collision_names()) {
    for (double tau : {0.6, 1.0, 1.7}) {
      auto sp = spec(4, 3, 16, op, tau, "walls");
      sp.boundary.wall_bottom = {-U, 0, 0};
      sp.boundary.wall_top = {U, 0, 0};
      auto s = make_solver(sp);
      // start from rest: the steady state must be reached and be linear to round-off
      s->initialize([](int, int, int) { return NodeState{}; });
      const int steps = static_cast<int>(40 * 16 * 16 / ((tau - 0.5) / 3.0));
      for (int k = 0; k < std::min(steps, 60000); ++k) s->step();
      INFO(op << " tau=" << tau);
      CHECK(couette_error(*s, U) < 1e-10);
    }
  }
}

TEST_CASE("lbm: Poiseuille profile from a body force", "[lbm]") {
  const int nz = 16;
  const double tau = 0.8, nu = (tau - 0.5) / 3.0, umax = 1e-3, g = 8 * nu * umax / (nz * nz);
  for (auto op : collision_names()) {
    auto s = make_solver(spec(3, 3, nz, op, tau, "walls"));
    s->set_uniform_force({g, 0, 0});
    s->initialize([&](int, int, int z) {
      NodeState n;
      n.u = {poiseuille_exact(z, nz, g, nu), 0, 0};
      n.grad[2] = g / (2 * nu) * (nz - 2 * (z + 0.5));
      return n;
    });
    for (int k = 0; k < 20000; ++k) s->step();
    double e = poiseuille_error(*s, g, nu);
    INFO(op << " error " << e);
    // TRT with Lambda = 3/16 puts the half-way wall exactly; BGK and the regularized operator have
    // the tau-dependent wall slip O((tau-1/2)^2 / nz^2)
    CHECK(e < (op == "trt" ? 1e-9 : 1e-2));
  }
}

TEST_CASE("lbm: stress boundary gives the simple shear with its zero plane at the centre", "[lbm]") {
  const int nz = 12;
  const double tau = 0.9, nu = (tau - 0.5) / 3.0, gdot = 1e-4;
  for (auto op : collision_names()) {
    auto sp = spec(3, 3, nz, op, tau, "stress");
    auto s = make_solver(sp);
    s->set_layer_force(stress_layer_force(nz, nu * gdot));
    s->initialize([](int, int, int) { return NodeState{}; });
    for (int k = 0; k < 20000; ++k) s->step();
    INFO(op);
    // interior layers: exactly linear; the two forced layers lag by O(gamma-dot dx) (docs/lbm.md)
    CHECK(couette_error(*s, gdot * nz / 2, 1) < 1e-8);
    CHECK(couette_error(*s, gdot * nz / 2, 0) < 0.03);
  }
}
