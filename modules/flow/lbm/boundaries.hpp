#pragma once
// Boundaries of the lattice (docs/lbm.md, "Boundaries"). x and y are always periodic; what happens
// at z = 0 and z = nz is a LatticeBoundary, chosen by name (`boundary`) from the boundary table
// (lattice_registry.hpp), where a plugin may add one. Built in:
//   periodic  periodic as well;
//   walls     half-way bounce-back at z = 0 and z = nz (lattice units, nodes at k + 1/2) with a wall
//             velocity: f_opp(i)(x, t+1) = f*_i(x, t) - 2 w_i rho0 (c_i . u_w) / c_s^2;
//   stress    the study's variant: free-slip (half-way specular reflection) planes at z = 0 and
//             z = nz, and the shear stress +-tau_w = mu gamma-dot imposed as a force density
//             +-tau_w / dx along x in the first and last node layers (see stress_layer_force).
//
// The kernel asks the boundary only where a population leaves through a z face, once per lattice
// row and step (link()), never per cell.

#include "modules/flow/lbm/lattice.hpp"

#include <array>
#include <string>
#include <vector>

namespace aggflow::lbm {

class LatticeSolver;

/// What the kernel needs to know about the z boundaries (lattice units).
struct BoundarySpec {
  std::string kind = "periodic";               ///< name in the boundary table
  std::array<double, 3> wall_bottom{0, 0, 0};  ///< velocity of the wall at z = 0
  std::array<double, 3> wall_top{0, 0, 0};     ///< velocity of the wall at z = nz
};

/// Where a population leaving the lattice through a z face is written: direction `direction` of
/// the node (x + c_ix or x, y, z), plus `correction`.
struct BoundaryLink {
  int direction = 0;
  int y = 0, z = 0;
  bool shift_x = true;    ///< the node's x is the source's x + c_ix (else the source's x)
  double correction = 0;  ///< added to the population (a deviation from the rest weight)
};

/// What drives the simple shear at the z faces (lattice units): the top face moves at +U, the
/// bottom at -U, with the wall shear stress tau_w = nu gamma-dot.
struct ShearDrive {
  int nz = 1;
  double wall_speed = 0;   ///< U = gamma-dot nz / 2
  double wall_stress = 0;  ///< tau_w
};

class LatticeBoundary {
 public:
  virtual ~LatticeBoundary() = default;
  /// Population i leaves node row (y, z) (x periodic along the row) towards y_to (wrapped) and
  /// z_to = z + c_iz, which is outside [0, nz): where it lands.
  virtual BoundaryLink link(int i, int y, int y_to, int z, int z_to, const Grid& g, const BoundarySpec& spec) const = 0;
  /// Periodic in z: populations re-enter at the other face, and the IBM's stencils wrap.
  virtual bool periodic_z() const { return false; }
  /// The faces drive the simple shear: the `shear` initial state is the linear profile.
  virtual bool drives_shear() const { return true; }
  /// Set what drives the flow on the solver (wall velocities, layer forces), before the initial state.
  virtual void drive(LatticeSolver& /*solver*/, const ShearDrive& /*d*/) const {}
  /// The largest lattice velocity of the flow (the Mach bound at start), given the shear drive and
  /// the uniform body force along x.
  virtual double max_velocity(const ShearDrive& d, double body_force_x, double nu) const;
  /// Node layers next to each face that the boundary forces: the Couette validation compares the
  /// layers inside them.
  virtual int forced_layers() const { return 0; }
};

/// Force per node layer (lattice units, momentum per cell per step) that imposes the wall shear
/// stress tau (lattice units, = nu_lattice * gamma-dot_lattice) for the `stress` boundary: -tau along x
/// in layer 0, +tau in layer nz-1, zero elsewhere. The resulting steady profile is
/// u_x(k) = gamma-dot (k + 1/2 - nz/2), i.e. the simple shear with its zero plane at the centre.
std::vector<std::array<double, 3>> stress_layer_force(int nz, double tau);

}  // namespace aggflow::lbm
