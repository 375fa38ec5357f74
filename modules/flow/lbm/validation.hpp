#pragma once
// Analytic references of the flow-solver validation cases (docs/lbm.md
// "Validation"), in lattice units. Shared by the `lbm` FlowModel (param `validation`) and the tests.

#include "modules/flow/lbm/solver.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace aggflow::lbm {

/// z coordinate of node layer k in lattice units, measured from the centre plane (walls at +-nz/2).
inline double z_centre(int k, int nz) { return k + 0.5 - 0.5 * nz; }

/// Couette between walls moving at -U (z = 0) and +U (z = nz): u_x = 2U z_centre / nz.
/// Returns max over nodes |u - u_exact| / U, leaving out `skip` layers next to each wall.
double couette_error(const LatticeSolver& s, double U, int skip = 0);

/// Poiseuille driven by the force density g along x between walls at rest at z = 0 and z = nz:
/// u_x = g / (2 nu) zeta (nz - zeta), zeta = k + 1/2. Returns max |u - u_exact| / max u_exact.
double poiseuille_error(const LatticeSolver& s, double g, double nu);
double poiseuille_exact(int k, int nz, double g, double nu);

/// Taylor–Green vortex in the x–y plane, wave number k = 2 pi / nx (nx = ny), amplitude U0:
/// u = U0 ( sin kx cos ky, -cos kx sin ky, 0 ), exact decay of the amplitude exp(-2 nu k^2 t).
NodeState taylor_green_state(int x, int y, int nx, int ny, double U0, double nu);
/// RMS velocity over the lattice (proportional to the amplitude).
double rms_velocity(const LatticeSolver& s);

/// Least-squares slope of ln A against t: the decay rate.
class DecayFit {
 public:
  void add(double t, double amplitude);
  double rate() const;
  std::size_t size() const { return t_.size(); }
  /// (t, log amplitude) pairs, interleaved (checkpoints).
  std::vector<double> samples() const;
  void set_samples(const std::vector<double>& v);

 private:
  std::vector<double> t_, l_;
};

/// The `validation` block of summary.json.
nlohmann::json validation_block(const std::string& name, const std::string& quantity, double value,
                                double reference, double error, double tolerance);

}  // namespace aggflow::lbm
