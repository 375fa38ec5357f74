#include "modules/flow/free_draining/free_draining.hpp"

#include <numbers>

namespace aggflow::modules {

void FreeDraining::declare(ParamDecl& d) {
  d.boolean("rotational_drag", true, "apply the Stokes torque -8 pi mu R^3 (omega - gamma-dot/2 e_y)");
}

FreeDraining::FreeDraining(const Params& p, const Scene& s)
    : mu_(s.physics.fluid_viscosity), shear_rate_(s.physics.shear_rate), rotation_(p.boolean("rotational_drag")) {}

Eigen::Vector3d FreeDraining::undisturbed_velocity(const Eigen::Vector3d& x) const {
  return {shear_rate_ * x.z(), 0.0, 0.0};
}

double FreeDraining::drag_coefficient(double r) const { return 6.0 * std::numbers::pi * mu_ * r; }

double FreeDraining::rotational_drag_coefficient(double r) const {
  return rotation_ ? 8.0 * std::numbers::pi * mu_ * r * r * r : 0.0;
}

void FreeDraining::mobility(const ParticleState& s, const std::vector<Eigen::Vector3d>& F,
                            const std::vector<Eigen::Vector3d>& T, Motion& out) const {
  // The inertia-free limit of the drag balance: v = u(x) + F / (6 pi mu R), omega = (gamma-dot/2) e_y +
  // T / (8 pi mu R^3) (docs/flow.md). Without rotational drag a sphere has no rotational mobility:
  // it turns with the flow's vorticity.
  const std::size_t n = s.size();
  out.v.resize(n);
  out.omega.resize(n);
  const double six_pi_mu = 6.0 * std::numbers::pi * mu_, eight_pi_mu = 8.0 * std::numbers::pi * mu_;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = s.radius[i];
    out.v[i] = undisturbed_velocity(s.x[i]) + F[i] / (six_pi_mu * r);
    out.omega[i] = Eigen::Vector3d(0.0, 0.5 * shear_rate_, 0.0);
    if (rotation_) out.omega[i] += T[i] / (eight_pi_mu * r * r * r);
  }
}

void FreeDraining::add_forces(const ParticleState& s, ForceAccumulator& acc, const Clock&) const {
  // Stokes (1851): F = -6 pi mu R (v - u(x)), T = -8 pi mu R^3 (omega - (1/2) curl u), with
  // u = gamma-dot z e_x and (1/2) curl u = (gamma-dot/2) e_y. In the linear form the drag enters beta
  // (implicit in the integrator) and the flow term enters gamma (docs/flow.md).
  const double six_pi_mu = 6.0 * std::numbers::pi * mu_, eight_pi_mu = 8.0 * std::numbers::pi * mu_;
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double r = s.radius[i];
    const double c = six_pi_mu * r;
    acc.beta[i] -= c;
    acc.gamma[i].x() += c * shear_rate_ * s.x[i].z();
    if (rotation_) {
      const double cr = eight_pi_mu * r * r * r;
      acc.beta_rot[i] -= cr;
      acc.gamma_rot[i].y() += cr * 0.5 * shear_rate_;
    }
  }
}

void FreeDraining::summary(nlohmann::json& j) const {
  j["flow"] = {{"model", "free_draining"}, {"lattice", false}};
}

}  // namespace aggflow::modules
