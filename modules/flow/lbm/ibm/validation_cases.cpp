#include "modules/flow/lbm/ibm/validation_cases.hpp"

#include "modules/flow/lbm/ibm/lbm_ibm_flow.hpp"
#include "modules/flow/lbm/validation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace aggflow::lbm::ibm {

double hydrodynamic_offset_dx(double tau) {
  // tools/lbm_work_precision.py --part coupled --retractions 0 --taus 0.65,0.8,1.0,1.5 (mean over R = 3..8)
  // At tau = 1 the table holds 0.36, the value calibrated first (docs/ibm.md; measured 0.361-0.367).
  static constexpr std::array<std::array<double, 2>, 4> kTable{{{0.65, 0.563}, {0.8, 0.457}, {1.0, 0.36}, {1.5, 0.207}}};
  if (tau <= kTable.front()[0]) return kTable.front()[1];
  if (tau >= kTable.back()[0]) return kTable.back()[1];
  for (std::size_t k = 1; k < kTable.size(); ++k)
    if (tau <= kTable[k][0]) {
      const double w = (tau - kTable[k - 1][0]) / (kTable[k][0] - kTable[k - 1][0]);
      return (1.0 - w) * kTable[k - 1][1] + w * kTable[k][1];
    }
  return kTable.back()[1];
}

double sangani_acrivos_K(double chi) {
  const double phi = std::numbers::pi / 6.0 * chi * chi * chi;
  const double c = std::cbrt(phi);
  const double inv = 1.0 - 1.7601 * c + phi - 1.5593 * phi * phi + 3.9799 * std::pow(phi, 8.0 / 3.0) -
                     3.0734 * std::pow(phi, 10.0 / 3.0);
  return 1.0 / inv;
}

double sangani_acrivos_reference(double chi) {
  if (std::abs(chi - 0.125) < 1e-9) return 1.2140;
  if (std::abs(chi - 0.25) < 1e-9) return 1.5304;
  if (std::abs(chi - 0.5) < 1e-9) return 2.8420;
  return sangani_acrivos_K(chi);
}

double hydrodynamic_radius(double F, double mu, double U, double L, double R_guess) {
  auto f = [&](double R) { return 6.0 * std::numbers::pi * mu * R * U * sangani_acrivos_K(2.0 * R / L) - F; };
  double lo = 0.3 * R_guess, hi = std::min(2.0 * R_guess, 0.6 * L);
  if (f(lo) * f(hi) > 0) return std::nan("");
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (f(lo) * f(mid) <= 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

nlohmann::json LbmIbmFlow::validation_result() const {
  if (validation_ == "none" || held_.empty()) return nullptr;
  auto tol = [&](double def) { return p_.has("ibm_validation_tolerance") ? p_.real("ibm_validation_tolerance") : def; };
  const double mu = phys_.fluid_viscosity, R = phys_.particle_radius, gd = phys_.shear_rate;
  const UnitMap& units = lbm_->units();
  if (validation_ == "sphere_drag") {
    const Grid& g = lbm_->solver().grid();
    const double L = g.nx * units.dx;
    const double U = mean_fluid_velocity().x();
    const double Fx = held_[0].force.x();
    const double K = Fx / (6.0 * std::numbers::pi * mu * R * U);
    const double chi = 2.0 * R / L;
    const double ref = sangani_acrivos_reference(chi);
    auto b = validation_block("sphere_drag", "drag factor K = F / (6 pi mu R U), periodic simple cubic array", K, ref,
                              std::abs(K - ref) / ref, tol(0.1));
    const double Rh = hydrodynamic_radius(Fx, mu, U, L, R);
    b["chi"] = chi;
    b["radius_dx"] = R / units.dx;
    b["hydrodynamic_radius_m"] = Rh;
    b["hydrodynamic_radius_offset_dx"] = (Rh - R) / units.dx;
    b["mean_velocity_m_s"] = U;
    b["force_N"] = Fx;
    return b;
  }
  if (validation_ == "sphere_torque") {
    const double ref = 8.0 * std::numbers::pi * mu * R * R * R * 0.5 * gd;
    const double T = held_[0].torque.y();
    return validation_block("sphere_torque", "torque T_y on a fixed sphere in shear (N m), ref 8 pi mu R^3 gamma-dot/2", T,
                            ref, std::abs(T - ref) / ref, tol(0.1));
  }
  if (validation_ == "sphere_spin") {
    const double ref = 0.5 * gd;
    const double w = last_omega_.empty() ? 0.0 : last_omega_[0].y();
    return validation_block("sphere_spin", "spin omega_y of a torque-free sphere in shear (1/s), ref gamma-dot/2", w, ref,
                            std::abs(w - ref) / ref, tol(0.05));
  }
  if (validation_ == "advection") {
    const double ref = last_x_.empty() ? 0.0 : gd * last_x_[0].z();
    const double v = last_v_.empty() ? 0.0 : last_v_[0].x();
    return validation_block("advection", "v_x of a free sphere off the zero plane (m/s), ref gamma-dot z_c", v, ref,
                            std::abs(v - ref) / std::abs(ref), tol(0.05));
  }
  return nullptr;
}

}  // namespace aggflow::lbm::ibm
