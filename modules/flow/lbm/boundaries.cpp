#include "modules/flow/lbm/boundaries.hpp"

#include "modules/flow/lbm/d3q19.hpp"
#include "modules/flow/lbm/lattice_registry.hpp"
#include "modules/flow/lbm/solver.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

namespace aggflow::lbm {

double LatticeBoundary::max_velocity(const ShearDrive& d, double, double) const {
  return drives_shear() ? std::abs(d.wall_speed) : 0.0;
}

std::vector<std::array<double, 3>> stress_layer_force(int nz, double tau) {
  std::vector<std::array<double, 3>> f(static_cast<std::size_t>(nz), {0.0, 0.0, 0.0});
  if (nz == 1) return f;
  f.front()[0] = -tau;
  f.back()[0] = tau;
  return f;
}

namespace {

class PeriodicBoundary final : public LatticeBoundary {
 public:
  BoundaryLink link(int i, int, int y_to, int, int z_to, const Grid& g, const BoundarySpec&) const override {
    return {i, y_to, z_to < 0 ? z_to + g.nz : z_to - g.nz, true, 0.0};
  }
  bool periodic_z() const override { return true; }
  bool drives_shear() const override { return false; }
};

class WallsBoundary final : public LatticeBoundary {
 public:
  BoundaryLink link(int i, int y, int, int z, int, const Grid&, const BoundarySpec& spec) const override {
    // half-way bounce-back into the source node, with the wall's momentum
    const auto& uw = kCz[i] > 0 ? spec.wall_top : spec.wall_bottom;
    return {opposite(i), y, z, false, -6.0 * kW[i] * (kCx[i] * uw[0] + kCy[i] * uw[1] + kCz[i] * uw[2])};
  }
  void drive(LatticeSolver& solver, const ShearDrive& d) const override {
    solver.set_wall_velocities({-d.wall_speed, 0, 0}, {d.wall_speed, 0, 0});
  }
  double max_velocity(const ShearDrive& d, double body_force_x, double nu) const override {
    double u = std::abs(d.wall_speed);
    if (body_force_x != 0.0)  // Poiseuille centre velocity
      u = std::max(u, std::abs(body_force_x) * d.nz * d.nz / (8.0 * nu));
    return u;
  }
};

class StressBoundary final : public LatticeBoundary {
 public:
  BoundaryLink link(int i, int, int y_to, int z, int, const Grid&, const BoundarySpec&) const override {
    return {reflect_z(i), y_to, z, true, 0.0};  // free-slip plane: specular reflection
  }
  void drive(LatticeSolver& solver, const ShearDrive& d) const override {
    solver.set_layer_force(stress_layer_force(d.nz, d.wall_stress));
  }
  // the two forced layers lag by O(gamma-dot dx)
  int forced_layers() const override { return 1; }
};

}  // namespace

void register_builtin_boundaries(BoundaryTable& t) {
  t.add({"walls", "half-way bounce-back walls moving at -+U = -+gamma-dot H/2 (z = 0, z = nz)", "built-in", {},
         std::make_shared<WallsBoundary>()});
  t.add({"stress", "shear stress imposed as a force in the boundary layers, free-slip planes", "built-in", {},
         std::make_shared<StressBoundary>()});
  t.add({"periodic", "periodic in z too", "built-in", {}, std::make_shared<PeriodicBoundary>()});
}

}  // namespace aggflow::lbm
