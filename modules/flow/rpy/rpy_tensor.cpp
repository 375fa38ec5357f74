#include "modules/flow/rpy/rpy_tensor.hpp"

#include <Eigen/Geometry>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace aggflow::modules::rpy {

namespace {
constexpr double kPi = std::numbers::pi;
}

PairBlocks pair_blocks(const Eigen::Vector3d& r, double a, double mu) {
  PairBlocks b;
  const double s = r.norm();
  if (s > 0.0) b.n = r / s;
  if (s >= 2.0 * a) {
    // Rotne & Prager 1969, Yamakawa 1970: the Oseen tensor with the Faxen corrections of both
    // spheres; rotlet and rotlet-dipole couplings (docs/flow.md, "rpy").
    const double a2 = a * a / (s * s);
    b.tt_iso = (1.0 + 2.0 * a2 / 3.0) / (8.0 * kPi * mu * s);
    b.tt_nn = (1.0 - 2.0 * a2) / (8.0 * kPi * mu * s);
    b.rr_iso = -1.0 / (16.0 * kPi * mu * s * s * s);
    b.rr_nn = 3.0 / (16.0 * kPi * mu * s * s * s);
    b.c = 1.0 / (8.0 * kPi * mu * s * s);
  } else {
    // Overlapping spheres (Wajnryb et al. 2013, eqs. 19-24 for equal radii): continuous with the
    // far form at r = 2a (value and slope of the isotropic parts) and positive definite.
    const double q = s / a;
    b.tt_iso = (1.0 - 9.0 * q / 32.0) / (6.0 * kPi * mu * a);
    b.tt_nn = (3.0 * q / 32.0) / (6.0 * kPi * mu * a);
    const double a3 = 8.0 * kPi * mu * a * a * a;
    b.rr_iso = (1.0 - 27.0 * q / 32.0 + 5.0 * q * q * q / 64.0) / a3;
    b.rr_nn = (9.0 * q / 32.0 - 3.0 * q * q * q / 64.0) / a3;
    b.c = q * (1.0 - 3.0 * q / 8.0) / (16.0 * kPi * mu * a * a);
  }
  return b;
}

void strain_disturbance(const Eigen::Vector3d& r, double a, const Eigen::Matrix3d& E, Eigen::Vector3d& du,
                        Eigen::Vector3d& dw) {
  // Sphere j in the strain E disturbs the flow by (Batchelor & Green 1972, eq. 2.4)
  //   u'(r) = -(5/2) a^3 (r.E.r) r / r^5 - (a^5/2) [2 E.r / r^5 - 5 (r.E.r) r / r^7];
  // sphere i moves with u' + (a^2/6) lap u' (Faxen) and turns with (1/2) curl u':
  //   du = -(5/2) (a/r)^3 (n.E.n) n ... written with n = r/|r| below, dw = (5/2) (a/r)^3 n x (E.n).
  const double s = std::max(r.norm(), 2.0 * a);
  if (r.squaredNorm() == 0.0) {
    du.setZero(), dw.setZero();
    return;
  }
  const Eigen::Vector3d n = r.normalized();
  const Eigen::Vector3d En = E * n;
  const double nEn = n.dot(En);
  const double a3 = std::pow(a / s, 3), a5 = a3 * (a / s) * (a / s);
  // stresslet (a^3/r^2) and its Faxen image plus the potential quadrupole (4/3 a^5/r^4 in all)
  du = s * (-2.5 * a3 * nEn * n - (4.0 / 3.0) * a5 * (2.0 * En - 5.0 * nEn * n));
  dw = 2.5 * a3 * n.cross(En);
}

Eigen::MatrixXd grand_mobility(const std::vector<Eigen::Vector3d>& x, double a, double mu) {
  const std::size_t n = x.size();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(6 * n, 6 * n);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  for (std::size_t i = 0; i < n; ++i) {
    M.block<3, 3>(6 * i, 6 * i) = I / (6.0 * kPi * mu * a);
    M.block<3, 3>(6 * i + 3, 6 * i + 3) = I / (8.0 * kPi * mu * a * a * a);
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const PairBlocks b = pair_blocks(x[i] - x[j], a, mu);
      const Eigen::Matrix3d nn = b.n * b.n.transpose();
      Eigen::Matrix3d X;  // X v = n x v
      X << 0, -b.n.z(), b.n.y(), b.n.z(), 0, -b.n.x(), -b.n.y(), b.n.x(), 0;
      M.block<3, 3>(6 * i, 6 * j) = b.tt_iso * I + b.tt_nn * nn;
      M.block<3, 3>(6 * i, 6 * j + 3) = -b.c * X;      // U_i = c T_j x n
      M.block<3, 3>(6 * i + 3, 6 * j) = -b.c * X;      // Omega_i = c F_j x n
      M.block<3, 3>(6 * i + 3, 6 * j + 3) = b.rr_iso * I + b.rr_nn * nn;
    }
  }
  return M;
}

namespace {

/// The particles' positions, forces and torques by component (contiguous, for the vector loop).
struct Columns {
  std::vector<double> x, y, z, fx, fy, fz, tx, ty, tz;
  void fill(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& F,
            const std::vector<Eigen::Vector3d>& T) {
    const std::size_t n = p.size();
    for (auto* v : {&x, &y, &z, &fx, &fy, &fz, &tx, &ty, &tz}) v->resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      x[j] = p[j].x(), y[j] = p[j].y(), z[j] = p[j].z();
      fx[j] = F[j].x(), fy[j] = F[j].y(), fz[j] = F[j].z();
      tx[j] = T[j].x(), ty[j] = T[j].y(), tz[j] = T[j].z();
    }
  }
};

struct Consts {
  double a2, a3, a5, k8, k16;
  double e[3][3];  // the rate of strain (zero without it)
};

/// Row i of the product over the separated spheres (r >= 2a): pair_blocks' far form and the
/// strain disturbance, fused (one square root and one division per pair), in one SIMD loop over j.
/// Overlapping and coincident pairs (and j = i) contribute nothing here; their number is returned
/// and row_overlaps adds them.
template <bool Strain>
[[gnu::always_inline]] inline int row_far(const Columns& c, std::size_t n, std::size_t i, const Consts& k,
                                          double* u, double* w) {
  const double* __restrict X = c.x.data();
  const double* __restrict Y = c.y.data();
  const double* __restrict Z = c.z.data();
  const double* __restrict FX = c.fx.data();
  const double* __restrict FY = c.fy.data();
  const double* __restrict FZ = c.fz.data();
  const double* __restrict TX = c.tx.data();
  const double* __restrict TY = c.ty.data();
  const double* __restrict TZ = c.tz.data();
  const double xi = X[i], yi = Y[i], zi = Z[i], four_a2 = 4.0 * k.a2;
  double ux = 0, uy = 0, uz = 0, wx = 0, wy = 0, wz = 0;
  int near = 0;
#pragma omp simd reduction(+ : ux, uy, uz, wx, wy, wz, near)
  for (std::size_t j = 0; j < n; ++j) {
    const double dx = xi - X[j], dy = yi - Y[j], dz = zi - Z[j];
    const double s2 = dx * dx + dy * dy + dz * dz;
    const bool far = s2 >= four_a2;
    near += far ? 0 : 1;
    const double on = far ? 1.0 : 0.0;
    const double inv = 1.0 / std::sqrt(far ? s2 : four_a2), inv2 = inv * inv;
    const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
    const double q2 = k.a2 * inv2, ki = on * k.k8 * inv;
    const double tt_iso = ki * (1.0 + (2.0 / 3.0) * q2), tt_nn = ki * (1.0 - 2.0 * q2);
    const double rr_iso = -on * k.k16 * inv2 * inv, rr_nn = -3.0 * rr_iso, cc = ki * inv;
    const double fx = FX[j], fy = FY[j], fz = FZ[j], tx = TX[j], ty = TY[j], tz = TZ[j];
    const double nf = nx * fx + ny * fy + nz * fz, nt = nx * tx + ny * ty + nz * tz;
    // U_i += tt F_j + c T_j x n, Omega_i += rr T_j + c F_j x n (pair_blocks)
    ux += tt_iso * fx + tt_nn * nf * nx + cc * (ty * nz - tz * ny);
    uy += tt_iso * fy + tt_nn * nf * ny + cc * (tz * nx - tx * nz);
    uz += tt_iso * fz + tt_nn * nf * nz + cc * (tx * ny - ty * nx);
    wx += rr_iso * tx + rr_nn * nt * nx + cc * (fy * nz - fz * ny);
    wy += rr_iso * ty + rr_nn * nt * ny + cc * (fz * nx - fx * nz);
    wz += rr_iso * tz + rr_nn * nt * nz + cc * (fx * ny - fy * nx);
    if constexpr (Strain) {  // strain_disturbance at r >= 2a
      const double ex = k.e[0][0] * nx + k.e[0][1] * ny + k.e[0][2] * nz;
      const double ey = k.e[1][0] * nx + k.e[1][1] * ny + k.e[1][2] * nz;
      const double ez = k.e[2][0] * nx + k.e[2][1] * ny + k.e[2][2] * nz;
      const double nen = nx * ex + ny * ey + nz * ez;
      const double c3 = on * k.a3 * inv2, c5 = on * k.a5 * inv2 * inv2, cw = 2.5 * c3 * inv;
      const double cn = -2.5 * c3 * nen + (20.0 / 3.0) * c5 * nen, ce = -(8.0 / 3.0) * c5;
      ux += cn * nx + ce * ex, uy += cn * ny + ce * ey, uz += cn * nz + ce * ez;
      wx += cw * (ny * ez - nz * ey), wy += cw * (nz * ex - nx * ez), wz += cw * (nx * ey - ny * ex);
    }
  }
  u[0] += ux, u[1] += uy, u[2] += uz, w[0] += wx, w[1] += wy, w[2] += wz;
  return near - 1;  // j = i is never far
}

/// Row i's overlapping and coincident pairs: pair_blocks' general path (Wajnryb et al. 2013) and
/// strain_disturbance at contact.
void row_overlaps(const std::vector<Eigen::Vector3d>& x, double a, double mu, const std::vector<Eigen::Vector3d>& F,
                  const std::vector<Eigen::Vector3d>& T, const Eigen::Matrix3d* E, std::size_t i, Eigen::Vector3d& u,
                  Eigen::Vector3d& w) {
  for (std::size_t j = 0; j < x.size(); ++j) {
    const Eigen::Vector3d d = x[i] - x[j];
    const double s2 = d.squaredNorm();
    if (j == i || s2 >= 4.0 * a * a) continue;
    const PairBlocks b = pair_blocks(d, a, mu);
    const Eigen::Vector3d& nv = b.n;
    u += b.tt_iso * F[j] + b.tt_nn * nv.dot(F[j]) * nv + b.c * T[j].cross(nv);
    w += b.rr_iso * T[j] + b.rr_nn * nv.dot(T[j]) * nv + b.c * F[j].cross(nv);
    if (E && s2 > 0.0) {
      Eigen::Vector3d du, dw;
      strain_disturbance(d, a, *E, du, dw);
      u += du, w += dw;
    }
  }
}

template <bool Strain>
int far_row_generic(const Columns& c, std::size_t n, std::size_t i, const Consts& k, double* u, double* w) {
  return row_far<Strain>(c, n, i, k, u, w);
}
template <bool Strain>
__attribute__((target("avx2,fma"))) int far_row_avx2(const Columns& c, std::size_t n, std::size_t i,
                                                     const Consts& k, double* u, double* w) {
  return row_far<Strain>(c, n, i, k, u, w);
}
template <bool Strain>
__attribute__((target("avx512f,avx512vl,avx512dq,avx2,fma,prefer-vector-width=512"))) int far_row_avx512(
    const Columns& c, std::size_t n, std::size_t i, const Consts& k, double* u, double* w) {
  return row_far<Strain>(c, n, i, k, u, w);
}

template <bool Strain>
int far_row(simd::Level level, const Columns& c, std::size_t n, std::size_t i, const Consts& k, double* u,
            double* w) {
  switch (level) {
    case simd::Level::avx512: return far_row_avx512<Strain>(c, n, i, k, u, w);
    case simd::Level::avx2: return far_row_avx2<Strain>(c, n, i, k, u, w);
    default: return far_row_generic<Strain>(c, n, i, k, u, w);
  }
}

}  // namespace

simd::Level default_simd_level() {
  static const simd::Level level = simd::cpu_level("RPY");
  return level;
}

void apply_mobility(const std::vector<Eigen::Vector3d>& x, double a, double mu, const std::vector<Eigen::Vector3d>& F,
                    const std::vector<Eigen::Vector3d>& T, std::vector<Eigen::Vector3d>& U,
                    std::vector<Eigen::Vector3d>& W, const Eigen::Matrix3d* E, const ProductOptions& opt) {
  // Row by row over every j != i (each pair twice): no two rows write the same sphere, so the rows
  // run on threads and the sum is the same on any number of them.
  const std::size_t n = x.size();
  // Kept between products (no allocation per call); the threads read the caller's through `c`.
  thread_local Columns scratch;
  scratch.fill(x, F, T);
  const Columns& c = scratch;
  Consts k{a * a, a * a * a, a * a * a * a * a, 1.0 / (8.0 * kPi * mu), 1.0 / (16.0 * kPi * mu), {}};
  for (int r = 0; r < 3; ++r)
    for (int q = 0; q < 3; ++q) k.e[r][q] = E ? (*E)(r, q) : 0.0;
  const double self_t = 1.0 / (6.0 * kPi * mu * a), self_r = 1.0 / (8.0 * kPi * mu * a * a * a);
  const simd::Level level = opt.level ? *opt.level : default_simd_level();
  const int threads = n >= opt.threads_from ? (opt.threads > 0 ? opt.threads : omp_get_max_threads()) : 1;
  const auto n_rows = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (std::ptrdiff_t r = 0; r < n_rows; ++r) {
    const auto i = static_cast<std::size_t>(r);
    Eigen::Vector3d u = self_t * F[i], w = self_r * T[i];
    const int overlaps = E ? far_row<true>(level, c, n, i, k, u.data(), w.data())
                           : far_row<false>(level, c, n, i, k, u.data(), w.data());
    if (overlaps > 0) row_overlaps(x, a, mu, F, T, E, i, u, w);
    U[i] += u, W[i] += w;
  }
}

}  // namespace aggflow::modules::rpy
