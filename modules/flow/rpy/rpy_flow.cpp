#include "modules/flow/rpy/rpy_flow.hpp"

#include "aggflow/error.hpp"
#include "modules/flow/lbm/validation.hpp"
#include "modules/flow/rpy/rpy_tensor.hpp"

#include <Eigen/Dense>
#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace aggflow::modules {

namespace {
constexpr double kPi = std::numbers::pi;
}

void RpyFlow::declare(ParamDecl& d) {
  d.boolean("shear_disturbance", true,
            "add the far-field disturbance of the shear by each force-free sphere (stresslet and its Faxen "
            "image; Batchelor & Green 1972)");
  d.string("validation", "none", "validation case written to summary.json")
      .choices({"none", "sedimentation", "rigid_translation", "shielding"});
  d.real_optional("validation_reference", "1", "reference value of the shielding case: the resolved (lbm_ibm) ratio "
                                               "of the same particles (summary.json ibm.warmup.shielding_ratio)")
      .positive();
  d.vector3("validation_direction", Eigen::Vector3d(0.0, 0.0, -1.0), "1",
            "direction of the force (sedimentation) or of the motion (rigid_translation) of the validation case");
  d.real_optional("validation_tolerance", "1", "tolerance of the validation case (default per case)").positive();
}

RpyFlow::RpyFlow(const Params& p, const Scene& s)
    : mu_(s.physics.fluid_viscosity),
      shear_rate_(s.physics.shear_rate),
      radius_(s.physics.particle_radius),
      shear_disturbance_(p.boolean("shear_disturbance")),
      validation_(p.str("validation")),
      validation_direction_(p.vec3("validation_direction")) {
  if (p.has("validation_tolerance")) validation_tolerance_ = p.real("validation_tolerance");
  if (p.has("validation_reference")) validation_reference_ = p.real("validation_reference");
  if (validation_ == "shielding" && !(validation_reference_ > 0.0))
    throw ConfigError(p.block + ".validation_reference", "flow 'rpy': validation 'shielding' needs validation_reference, "
                                                         "the resolved ratio it is compared with (docs/flow.md)");
  if (validation_ != "none" && !(validation_direction_.norm() > 0.0))
    throw ConfigError(p.block + ".validation_direction", "flow 'rpy': validation_direction must not be zero");
  validation_direction_.normalize();
}

void RpyFlow::setup(const Scene& s, const ParticleState& state) {
  if (s.integrator && !s.integrator->uses_mobility())
    throw ConfigError("flow", "flow 'rpy' couples every particle through a mobility matrix and has no per-particle "
                              "drag for an explicit update; use integrator 'overdamped'");
  // The overlapping-sphere blocks (Wajnryb et al. 2013) are those of equal spheres: the study's
  // particles are monodisperse.
  if (state.size() > 0) radius_ = state.radius[0];
  for (std::size_t i = 0; i < state.size(); ++i)
    if (std::abs(state.radius[i] - radius_) > 1e-9 * radius_)
      throw ConfigError("flow", fmt::format("flow 'rpy' needs equal radii (the mobility of overlapping spheres is that "
                                            "of equal ones); particle {} has radius {:g} m, particle 0 {:g} m",
                                            i, state.radius[i], radius_));
  if (validation_ != "none") validation_json_ = validation_result(state);
}

Eigen::Vector3d RpyFlow::undisturbed_velocity(const Eigen::Vector3d& x) const { return {shear_rate_ * x.z(), 0.0, 0.0}; }

Eigen::Matrix3d RpyFlow::strain_rate() const {
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  E(0, 2) = E(2, 0) = 0.5 * shear_rate_;
  return E;
}

double RpyFlow::drag_coefficient(double r) const { return 6.0 * kPi * mu_ * r; }
double RpyFlow::rotational_drag_coefficient(double r) const { return 8.0 * kPi * mu_ * r * r * r; }

void RpyFlow::mobility(const ParticleState& s, const std::vector<Eigen::Vector3d>& F,
                       const std::vector<Eigen::Vector3d>& T, Motion& out) const {
  // v_i = u(x_i) + sum_j (M_tt F_j + M_tr T_j) + disturbance of the shear by the other spheres,
  // omega_i = (gamma-dot/2) e_y + sum_j (M_rt F_j + M_rr T_j) + its rotation (docs/flow.md, "rpy").
  const std::size_t n = s.size();
  out.v.resize(n);
  out.omega.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.v[i] = undisturbed_velocity(s.x[i]);
    out.omega[i] = Eigen::Vector3d(0.0, 0.5 * shear_rate_, 0.0);
  }
  const Eigen::Matrix3d E = strain_rate();
  rpy::apply_mobility(s.x, radius_, mu_, F, T, out.v, out.omega, shear_disturbance_ && shear_rate_ != 0.0 ? &E : nullptr);
}

double RpyFlow::rigid_motion_shielding(const ParticleState& s) const {
  // The rigid-body motion of the undisturbed shear about the centroid, v_i = u(x_c) + Omega x (x_i - x_c),
  // omega_i = Omega = gamma-dot/2 e_y (the motion lbm_ibm's warm-up imposes). The forces and torques
  // that hold the spheres in it solve M (F, T) = (v - u(x_i) - du_i, omega - Omega - dw_i), with
  // du, dw the strain disturbance (if shear_disturbance); free draining needs F_i = zeta (v_i - u(x_i)).
  const std::size_t n = s.size();
  const Eigen::Vector3d c = s.centroid(), spin(0.0, 0.5 * shear_rate_, 0.0);
  const double zeta = 6.0 * kPi * mu_ * radius_;
  std::vector<Eigen::Vector3d> zero(n, Eigen::Vector3d::Zero()), du(n, Eigen::Vector3d::Zero()),
      dw(n, Eigen::Vector3d::Zero());
  const Eigen::Matrix3d E = strain_rate();
  if (shear_disturbance_) rpy::apply_mobility(s.x, radius_, mu_, zero, zero, du, dw, &E);
  Eigen::VectorXd rhs(6 * n);
  double free_draining = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d slip = undisturbed_velocity(c) + spin.cross(s.x[i] - c) - undisturbed_velocity(s.x[i]);
    rhs.segment<3>(6 * i) = slip - du[i];
    rhs.segment<3>(6 * i + 3) = -dw[i];
    free_draining += zeta * slip.norm();
  }
  const Eigen::VectorXd f = rpy::grand_mobility(s.x, radius_, mu_).ldlt().solve(rhs);
  double resolved = 0.0;
  for (std::size_t i = 0; i < n; ++i) resolved += f.segment<3>(6 * i).norm();
  return resolved / free_draining;
}

nlohmann::json RpyFlow::validation_result(const ParticleState& s) const {
  const double a = radius_, stokes = 6.0 * kPi * mu_ * a;
  const Eigen::Vector3d d = validation_direction_;
  auto tol = [&](double def) { return validation_tolerance_ > 0.0 ? validation_tolerance_ : def; };
  if (validation_ == "shielding") {
    const double value = rigid_motion_shielding(s);
    return lbm::validation_block("rpy_shielding",
                                 "forces holding the particles in the rigid-body motion of the shear about their "
                                 "centroid, summed magnitudes, over free draining; reference: the resolved (LBM+IBM) "
                                 "ratio (validation_reference)",
                                 value, validation_reference_, std::abs(value / validation_reference_ - 1.0), tol(0.15));
  }
  if (s.size() != 2)
    throw ConfigError("flow.validation", fmt::format("flow 'rpy': the validation cases need two spheres, not {}", s.size()));
  const Eigen::Vector3d r = s.x[1] - s.x[0];
  const double rho = r.norm() / a, c = std::abs(r.normalized().dot(d));
  const bool along = c > 1.0 - 1e-9, across = c < 1e-9;
  if (!along && !across)
    throw ConfigError("flow.validation_direction", "flow 'rpy': the validation direction must be along the line of "
                                                   "centres or perpendicular to it");
  if (validation_ == "sedimentation") {
    // Two equal spheres under the same force F: U = (x11 + x12) F/(6 pi mu a) along the line of
    // centres, (y11 + y12) across. Far-field forms of the exact functions (Batchelor 1976, J. Fluid
    // Mech. 74, 1; Jeffrey & Onishi 1984 give further terms): x11 = 1 - 15/(4 rho^4), x12 = 3/(2 rho) - 1/rho^3,
    // y11 = 1 - 17/(16 rho^6), y12 = 3/(4 rho) + 1/(2 rho^3); next terms O(rho^-6) and O(rho^-7),
    // O(rho^-8) and O(rho^-9). RPY keeps the pair terms exactly and omits the self-corrections.
    std::vector<Eigen::Vector3d> F(2, d), T(2, Eigen::Vector3d::Zero()), U(2, Eigen::Vector3d::Zero()),
        W(2, Eigen::Vector3d::Zero());
    rpy::apply_mobility(s.x, a, mu_, F, T, U, W);
    const double value = 0.5 * (U[0] + U[1]).dot(d) * stokes;
    const double ref = along ? 1.0 + 1.5 / rho - std::pow(rho, -3) - 3.75 * std::pow(rho, -4)
                             : 1.0 + 0.75 / rho + 0.5 * std::pow(rho, -3) - (17.0 / 16.0) * std::pow(rho, -6);
    const double err = std::abs(value / ref - 1.0);
    return lbm::validation_block(along ? "rpy_sedimentation_along" : "rpy_sedimentation_across",
                                 fmt::format("settling velocity of two spheres (rho = r/a = {:.4g}) over F/(6 pi mu a), "
                                             "reference Batchelor 1976 through O(rho^-{})",
                                             rho, along ? 4 : 6),
                                 value, ref, err, tol(along ? 0.015 : 1e-3));
  }
  // rigid_translation: the doublet moves rigidly (U_i = d, Omega_i = 0); the forces and torques that
  // do it follow from the grand mobility. Drag factor lambda = F / (6 pi mu a U) per sphere; for two
  // touching spheres along their line of centres Stimson & Jeffery (1926) give 0.6451.
  if (!along || rho > 2.0 + 1e-2)
    throw ConfigError("flow.validation", "flow 'rpy': rigid_translation compares with Stimson & Jeffery (1926): two "
                                         "touching spheres (gap < 0.01 a) moving along their line of centres");
  const Eigen::MatrixXd M = rpy::grand_mobility(s.x, a, mu_);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(12);
  u.segment<3>(0) = d, u.segment<3>(6) = d;
  const Eigen::VectorXd f = M.ldlt().solve(u);
  const double value = 0.5 * (f.segment<3>(0) + f.segment<3>(6)).dot(d) / stokes;
  const double ref = 0.6451;
  return lbm::validation_block("rpy_doublet_drag", "drag factor F/(6 pi mu a U) of two touching spheres moving along "
                                                   "their line of centres, reference Stimson & Jeffery 1926",
                               value, ref, std::abs(value / ref - 1.0), tol(0.05));
}

void RpyFlow::summary(nlohmann::json& j) const {
  // the product's vector instructions: the result differs between them by round-off
  j["flow"] = {{"model", "rpy"},
               {"lattice", false},
               {"shear_disturbance", shear_disturbance_},
               {"vector_level", simd::name(rpy::default_simd_level())}};
  if (!validation_json_.is_null()) j["validation"] = validation_json_;
}

}  // namespace aggflow::modules
