#pragma once
// The built-in collision operators (docs/lbm.md, "Collision operators"), registered in the collision
// table by lattice_registry.cpp (a plugin adds its own with add_collision, solver_kernel.hpp). Each
// operates in place on the 19 deviations g_i = f_i - w_i (rho0 = 1) of one cell, with the force
// density F of that cell (lattice units: momentum added per cell per step). All three share the same treatment of the force:
// the velocity is u = (j + F/2)/rho with j = sum_i g_i c_i, the post-collision momentum is rho u + F/2
// (half of the force before collision, half after: Eggels & Somers 1995, and equivalently Guo et al.
// 2002 for BGK/TRT), and the momentum flux receives the second-order correction (1 - omega/2)(uF + Fu).
//
//   bgk            single relaxation time omega = 1/tau, Guo forcing.
//   trt            two relaxation times: omega+ = 1/tau (viscosity), omega- from the magic parameter
//                  Lambda = (1/omega+ - 1/2)(1/omega- - 1/2) (3/16: half-way walls exact for Poiseuille).
//                  Guo forcing split into its even and odd parts.
//   eggels_somers  the operator of Eggels & Somers (1995), docs/lbm.md: project onto density, momentum and
//                  momentum flux; relax the non-equilibrium flux with omega; discard the ghost moments;
//                  rebuild the populations from these 10 moments.

#include "modules/flow/lbm/d3q19.hpp"

namespace aggflow::lbm {

/// Relaxation rates shared by the operators (lattice units).
struct Relaxation {
  double omega = 1.0;        ///< 1/tau, sets nu = c_s^2 (tau - 1/2)
  double omega_minus = 1.0;  ///< TRT odd rate
};

inline double trt_omega_minus(double omega, double magic) {
  double tp = 1.0 / omega - 0.5;
  return 1.0 / (0.5 + magic / tp);
}

template <class T>
struct Bgk {
  static constexpr const char* name = "bgk";
  T w, cf;  // omega, 1 - omega/2
  explicit Bgk(const Relaxation& r) : w(static_cast<T>(r.omega)), cf(static_cast<T>(1.0 - 0.5 * r.omega)) {}

  [[gnu::always_inline]] inline void operator()(T* __restrict g, T fx, T fy, T fz) const {
    T drho = 0, jx = 0, jy = 0, jz = 0;
    #pragma GCC unroll 19
    for (int i = 0; i < kQ; ++i) {
      drho += g[i];
      jx += kCx[i] * g[i];
      jy += kCy[i] * g[i];
      jz += kCz[i] * g[i];
    }
    const T rho = T(1) + drho, ir = T(1) / rho;
    const T ux = (jx + T(0.5) * fx) * ir, uy = (jy + T(0.5) * fy) * ir, uz = (jz + T(0.5) * fz) * ir;
    const T u2 = T(1.5) * (ux * ux + uy * uy + uz * uz);
    const T uf = ux * fx + uy * fy + uz * fz;
    #pragma GCC unroll 19
    for (int i = 0; i < kQ; ++i) {
      const T wi = static_cast<T>(kW[i]);
      const T cu = kCx[i] * ux + kCy[i] * uy + kCz[i] * uz;
      const T cf_ = kCx[i] * fx + kCy[i] * fy + kCz[i] * fz;
      const T geq = wi * (drho + rho * (T(3) * cu + T(4.5) * cu * cu - u2));
      const T src = wi * cf * (T(3) * (cf_ - uf) + T(9) * cu * cf_);
      g[i] = g[i] - w * (g[i] - geq) + src;
    }
  }
};

template <class T>
struct Trt {
  static constexpr const char* name = "trt";
  T wp, wm, cp, cm;
  explicit Trt(const Relaxation& r)
      : wp(static_cast<T>(r.omega)), wm(static_cast<T>(r.omega_minus)), cp(static_cast<T>(1.0 - 0.5 * r.omega)),
        cm(static_cast<T>(1.0 - 0.5 * r.omega_minus)) {}

  [[gnu::always_inline]] inline void operator()(T* __restrict g, T fx, T fy, T fz) const {
    T drho = 0, jx = 0, jy = 0, jz = 0;
    #pragma GCC unroll 19
    for (int i = 0; i < kQ; ++i) {
      drho += g[i];
      jx += kCx[i] * g[i];
      jy += kCy[i] * g[i];
      jz += kCz[i] * g[i];
    }
    const T rho = T(1) + drho, ir = T(1) / rho;
    const T ux = (jx + T(0.5) * fx) * ir, uy = (jy + T(0.5) * fy) * ir, uz = (jz + T(0.5) * fz) * ir;
    const T u2 = T(1.5) * (ux * ux + uy * uy + uz * uz);
    const T uf = ux * fx + uy * fy + uz * fz;
    // rest population: even only
    g[0] = g[0] - wp * (g[0] - static_cast<T>(kW[0]) * (drho - rho * u2)) + cp * static_cast<T>(kW[0]) * T(-3) * uf;
    #pragma GCC unroll 19
    for (int i = 1; i < kQ; i += 2) {
      const int o = i + 1;
      const T wi = static_cast<T>(kW[i]);
      const T cu = kCx[i] * ux + kCy[i] * uy + kCz[i] * uz;
      const T cf_ = kCx[i] * fx + kCy[i] * fy + kCz[i] * fz;
      const T eqp = wi * (drho + rho * (T(4.5) * cu * cu - u2));
      const T eqm = wi * rho * T(3) * cu;
      const T sp = wi * (T(9) * cu * cf_ - T(3) * uf);
      const T sm = wi * T(3) * cf_;
      const T gp = T(0.5) * (g[i] + g[o]), gm = T(0.5) * (g[i] - g[o]);
      const T dp = -wp * (gp - eqp) + cp * sp;
      const T dm = -wm * (gm - eqm) + cm * sm;
      g[i] += dp + dm;
      g[o] += dp - dm;
    }
  }
};

template <class T>
struct EggelsSomers {
  static constexpr const char* name = "eggels_somers";
  T w1, cf;  // 1 - omega, 1 - omega/2
  explicit EggelsSomers(const Relaxation& r) : w1(static_cast<T>(1.0 - r.omega)), cf(static_cast<T>(1.0 - 0.5 * r.omega)) {}

  // The moments and the update by opposite pairs (i, i + 1 = opp(i)), c_{i+1} = -c_i: the pair's
  // sum s carries the even moments (rho, Pi), its difference d the odd ones (j); after the update
  // the pair shares its even part w (drho + 4.5 q) and splits by the odd part 3 w c.m.
  [[gnu::always_inline]] inline void operator()(T* __restrict g, T fx, T fy, T fz) const {
    T s[9], d[9];
    #pragma GCC unroll 9
    for (int p = 0; p < 9; ++p) {
      s[p] = g[2 * p + 1] + g[2 * p + 2];
      d[p] = g[2 * p + 1] - g[2 * p + 2];
    }
    T drho = g[0], jx = 0, jy = 0, jz = 0, pxx = 0, pyy = 0, pzz = 0, pxy = 0, pxz = 0, pyz = 0;
    #pragma GCC unroll 9
    for (int p = 0; p < 9; ++p) {
      const int i = 2 * p + 1;
      drho += s[p];
      jx += kCx[i] * d[p];
      jy += kCy[i] * d[p];
      jz += kCz[i] * d[p];
      pxx += kCx[i] * kCx[i] * s[p];
      pyy += kCy[i] * kCy[i] * s[p];
      pzz += kCz[i] * kCz[i] * s[p];
      pxy += kCx[i] * kCy[i] * s[p];
      pxz += kCx[i] * kCz[i] * s[p];
      pyz += kCy[i] * kCz[i] * s[p];
    }
    const T rho = T(1) + drho, ir = T(1) / rho;
    const T ux = (jx + T(0.5) * fx) * ir, uy = (jy + T(0.5) * fy) * ir, uz = (jz + T(0.5) * fz) * ir;
    // P = Pi - rho c_s^2 I (deviation form: sum g cc - drho/3 I); new P = rho uu + (1-omega) P_neq + (1-omega/2)(uF+Fu)
    const T third = T(1) / T(3);
    const T rxx = rho * ux * ux, ryy = rho * uy * uy, rzz = rho * uz * uz;
    const T rxy = rho * ux * uy, rxz = rho * ux * uz, ryz = rho * uy * uz;
    const T Pxx = rxx + w1 * (pxx - third * drho - rxx) + cf * T(2) * ux * fx;
    const T Pyy = ryy + w1 * (pyy - third * drho - ryy) + cf * T(2) * uy * fy;
    const T Pzz = rzz + w1 * (pzz - third * drho - rzz) + cf * T(2) * uz * fz;
    const T Pxy = rxy + w1 * (pxy - rxy) + cf * (ux * fy + uy * fx);
    const T Pxz = rxz + w1 * (pxz - rxz) + cf * (ux * fz + uz * fx);
    const T Pyz = ryz + w1 * (pyz - ryz) + cf * (uy * fz + uz * fy);
    const T tr3 = third * (Pxx + Pyy + Pzz);
    const T mx = rho * ux + T(0.5) * fx, my = rho * uy + T(0.5) * fy, mz = rho * uz + T(0.5) * fz;
    g[0] = static_cast<T>(kW[0]) * (drho - T(4.5) * tr3);
    #pragma GCC unroll 9
    for (int p = 0; p < 9; ++p) {
      const int i = 2 * p + 1;
      const T cx = kCx[i], cy = kCy[i], cz = kCz[i], w = static_cast<T>(kW[i]);
      const T q = cx * cx * Pxx + cy * cy * Pyy + cz * cz * Pzz + T(2) * (cx * cy * Pxy + cx * cz * Pxz + cy * cz * Pyz) - tr3;
      const T even = w * (drho + T(4.5) * q), odd = (T(3) * w) * (cx * mx + cy * my + cz * mz);
      g[i] = even + odd;
      g[i + 1] = even - odd;
    }
  }
};

}  // namespace aggflow::lbm
