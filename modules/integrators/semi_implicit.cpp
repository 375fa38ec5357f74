#include "modules/integrators/semi_implicit.hpp"

#include "aggflow/system.hpp"

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace aggflow::modules {

void SemiImplicit::declare(ParamDecl& d) {
  d.string("position_update", "study",
           "study: x += dt v1 + dt/2 (v1 - v0) as printed (eq. 8); trapezoidal: x += dt (v0 + v1)/2; "
           "euler: x += dt v1")
      .choices({"study", "trapezoidal", "euler"});
  d.real("stability_safety", 0.9, "1", "fraction of the linear stability limit reported as the bound")
      .min(0.0, true).max(1.0);
}

SemiImplicit::SemiImplicit(const Params& p, const Scene&) : safety_(p.real("stability_safety")) {
  const auto& u = p.str("position_update");
  update_ = u == "study" ? PositionUpdate::Study : u == "trapezoidal" ? PositionUpdate::Trapezoidal : PositionUpdate::Euler;
}

namespace {
// Position weights: x1 = x0 + dt (w1 v1 + w0 v0).
constexpr double w1(SemiImplicit::PositionUpdate u) {
  return u == SemiImplicit::PositionUpdate::Study ? 1.5 : u == SemiImplicit::PositionUpdate::Trapezoidal ? 0.5 : 1.0;
}
constexpr double w0(SemiImplicit::PositionUpdate u) {
  return u == SemiImplicit::PositionUpdate::Study ? -0.5 : u == SemiImplicit::PositionUpdate::Trapezoidal ? 0.5 : 0.0;
}

template <SemiImplicit::PositionUpdate U>
void update(ParticleState& s, const ForceAccumulator& acc, double dt) {
  constexpr double a1 = w1(U), a0 = w0(U);
  const std::size_t n = s.size();
  // Plain arrays and one division per particle and motion (the divisions dominated this loop).
  Eigen::Vector3d* x = s.x.data();
  Eigen::Vector3d* v = s.v.data();
  Eigen::Vector3d* w = s.omega.data();
  const double* mass = s.mass.data();
  const double* inertia = s.inertia.data();
  const double inv_dt = 1.0 / dt, a1dt = a1 * dt, a0dt = a0 * dt;
  for (std::size_t i = 0; i < n; ++i) {
    // The reference study's eq. 7 (docs/integrators.md): v(t+dt) = [(m - alpha)/dt v(t) + gamma] / [(m - alpha)/dt - beta].
    const double mt = (mass[i] - acc.alpha[i]) * inv_dt;
    const Eigen::Vector3d v0 = v[i];
    const Eigen::Vector3d v1 = (mt * v0 + acc.gamma[i]) * (1.0 / (mt - acc.beta[i]));
    v[i] = v1;
    if constexpr (a0 == 0.0)
      x[i] += a1dt * v1;
    else
      x[i] += a1dt * v1 + a0dt * v0;
    const double jt = (inertia[i] - acc.alpha_rot[i]) * inv_dt;
    w[i] = (jt * w[i] + acc.gamma_rot[i]) * (1.0 / (jt - acc.beta_rot[i]));
  }
}
}  // namespace

double SemiImplicit::advance(System& sys) {
  const double dt = sys.clock().dt;
  ForceAccumulator& acc = sys.forces();
  sys.evaluate(sys.state(), acc, sys.clock());
  step(sys.state(), acc, dt);
  sys.commit(dt);
  return dt;
}

Eigen::Vector3d SemiImplicit::mean_velocity(double m_eff, const Eigen::Vector3d& v0, const Eigen::Vector3d& gamma,
                                            double beta, double dt, long long steps) const {
  // Mean of v_k over k = 1..n of v_k = (mt v_{k-1} + gamma) / (mt - beta), gamma and beta constant:
  // v_k = v_inf + (v0 - v_inf) q^k with q = mt / (mt - beta), v_inf = gamma / -beta.
  const double mt = std::max(0.0, m_eff) / dt;
  if (!(beta < 0)) return v0;
  const Eigen::Vector3d vinf = gamma / (-beta);
  const double q = mt / (mt - beta);
  const double n = static_cast<double>(std::max<long long>(1, steps));
  const double f = q >= 1.0 ? 1.0 : (q <= 0.0 ? 0.0 : q * (1.0 - std::pow(q, n)) / ((1.0 - q) * n));
  return vinf + (v0 - vinf) * f;
}

void SemiImplicit::step(ParticleState& s, const ForceAccumulator& acc, double dt) const {
  switch (update_) {
    case PositionUpdate::Study: update<PositionUpdate::Study>(s, acc, dt); break;
    case PositionUpdate::Trapezoidal: update<PositionUpdate::Trapezoidal>(s, acc, dt); break;
    case PositionUpdate::Euler: update<PositionUpdate::Euler>(s, acc, dt); break;
  }
}

double SemiImplicit::amplification(PositionUpdate u, double m, double c, double k, double dt) {
  // Linear test problem m x'' = -c x' - k x with the force evaluated at x0 (explicit in the pair
  // forces, implicit in the drag): v1 = (m/dt v0 - k x0) / (m/dt + c), x1 = x0 + dt (w1 v1 + w0 v0).
  const double a = m / dt;
  Eigen::Matrix2d A;
  const double vx = -k / (a + c), vv = a / (a + c);
  A << 1.0 + dt * w1(u) * vx, dt * (w1(u) * vv + w0(u)), vx, vv;
  return A.eigenvalues().cwiseAbs().maxCoeff();
}

double SemiImplicit::max_stable_dt(const StabilityInput& in, std::string& why) const {
  // A particle with z bonds of stiffness k: the largest eigenvalue of the bond network's stiffness
  // matrix is at most 2 z k (Gershgorin), the relevant stiffness for the fastest mode.
  const double z = std::max(1, in.max_neighbors);
  const double k = 2.0 * z * in.normal_stiffness;
  const double m = in.mass;
  if (!(k > 0.0) || !(m > 0.0)) {
    why = "no pair stiffness: unconditionally stable for the drag (implicit)";
    return std::numeric_limits<double>::infinity();
  }
  auto limit = [&](double mm, double cc, double kk) {
    // Bisection on log dt for the spectral radius crossing 1.
    double lo = 1e-18, hi = 1.0;
    if (amplification(update_, mm, cc, kk, hi) <= 1.0 + 1e-12) return hi;
    for (int it = 0; it < 200; ++it) {
      double mid = std::sqrt(lo * hi);
      (amplification(update_, mm, cc, kk, mid) <= 1.0 + 1e-12 ? lo : hi) = mid;
    }
    return lo;
  };
  const double dt_t = limit(m, in.drag, k);
  // Rotation: a tangential spring at lever arm R resists relative rotation with stiffness ~ k_t (2R)^2.
  double dt = dt_t;
  std::string which = "translation";
  if (in.tangential_stiffness > 0.0 && in.inertia > 0.0) {
    const double r2 = in.inertia / (0.4 * m);  // R^2 of a solid sphere
    const double kr = 2.0 * z * in.tangential_stiffness * 4.0 * r2;
    const double dt_r = limit(in.inertia, in.rotational_drag, kr);
    if (dt_r < dt) dt = dt_r, which = "rotation";
  }
  why = fmt::format("linear stability of the '{}' update for the stiffest bond (k = {:.3g} N/m at the Born wall "
                    "loaded by (Fn)max, x 2z with z = {} bonds), m = {:.3g} kg, drag {:.3g} kg/s; limit {:.3g} s "
                    "({}), times safety {:g}",
                    update_ == PositionUpdate::Study ? "study" : update_ == PositionUpdate::Trapezoidal ? "trapezoidal" : "euler",
                    in.normal_stiffness, in.max_neighbors, m, in.drag, dt, which, safety_);
  return safety_ * dt;
}

}  // namespace aggflow::modules
