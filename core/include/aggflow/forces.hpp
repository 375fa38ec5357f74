#pragma once
// The kernel's force accumulator in the study's linear form (docs/integrators.md, design.md):
//   sum F = alpha * dv/dt + beta * v + gamma,   sum T = alpha_rot * domega/dt + beta_rot * omega + gamma_rot.
// Components add to the coefficients; the integrator solves the linear update.

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace aggflow {

struct ForceAccumulator {
  std::vector<double> alpha;                ///< acceleration coefficient, kg (e.g. inner-fluid inertia)
  std::vector<double> beta;                 ///< velocity coefficient, kg/s (negative for a drag)
  std::vector<Eigen::Vector3d> gamma;       ///< motion-independent force, N
  std::vector<double> alpha_rot;            ///< angular-acceleration coefficient, kg m^2
  std::vector<double> beta_rot;             ///< angular-velocity coefficient, kg m^2/s
  std::vector<Eigen::Vector3d> gamma_rot;   ///< motion-independent torque, N m

  std::size_t size() const { return gamma.size(); }
  void reset(std::size_t n);  ///< resize to n and zero every coefficient
};

}  // namespace aggflow
