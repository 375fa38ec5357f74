#pragma once
// Tangential springs between bonded particles: a sliding spring against the relative tangential
// displacement of the contact points and a bending (rolling) spring against the relative rotation,
// each capped at the critical elongation d_max. The restoring, angular-momentum-conserving reading
// of Becker & Briesen (2008) derived in docs/interactions.md §3.

#include "aggflow/components.hpp"
#include "aggflow/params.hpp"

#include "aggflow/pair_geometry.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <cstddef>
#include <string>

namespace aggflow::modules {

namespace spring {

/// Layout of one pair's history row (kernel-owned, zero for a new pair).
enum : std::size_t {
  kSlide = 0,    ///< sliding elongation xi_s (3), m
  kBend = 3,     ///< bending elongation xi_b (3), m
  kNormal = 6,   ///< n_ij when the row was last updated (3)
  kBonded = 9,   ///< 1 while the spring exists
  kWidth = 10,
};

struct Settings {
  double k_t = 2.5e-4;          ///< N/m
  double d_max_rel = 0.02;      ///< d_max as a fraction of the (mean) particle diameter
  double bond_gap = 1e-9;       ///< a spring exists while the surface gap is below this, m
  bool bending = true;
  double bending_lever_rel = 2.0;  ///< bending lever as a multiple of the (mean) radius
  /// At d_max a spring slides at its cap (false: perfectly plastic, the default) or is replaced by
  /// an unloaded one anchored where the particles are (true: `cap_mode: reset`, docs/interactions.md §4.4).
  bool cap_reset = false;
};

/// Loads of one pair: force on j (i gets -f_j) and torques on i and j.
struct Load {
  Eigen::Vector3d f_j = Eigen::Vector3d::Zero();
  Eigen::Vector3d t_i = Eigen::Vector3d::Zero();
  Eigen::Vector3d t_j = Eigen::Vector3d::Zero();
};

/// Rotate v by the smallest rotation that takes unit n0 to unit n1 (Rodrigues' formula with the
/// unnormalised axis k = n0 x n1: v' = v c + k x v + k (k.v)/(1 + c), c = n0.n1).
inline Eigen::Vector3d rotate_between(const Eigen::Vector3d& v, const Eigen::Vector3d& n0, const Eigen::Vector3d& n1) {
  const double c = n0.dot(n1);
  if (c <= -1.0 + 1e-12) return v;  // the pair axis cannot flip within one step; nothing sensible to do
  const Eigen::Vector3d k = n0.cross(n1);
  return c * v + k.cross(v) + k * (k.dot(v) / (1.0 + c));
}

/// Rotate v about unit axis n by angle phi (Rodrigues).
inline Eigen::Vector3d rotate_about(const Eigen::Vector3d& v, const Eigen::Vector3d& n, double phi) {
  double c, s;
  pair::small_angle_cos_sin(phi, c, s);
  return c * v + s * n.cross(v) + (1.0 - c) * n * n.dot(v);
}

/// Cap |xi| at d (the spring stops elongating: docs/interactions.md). Returns true when it capped.
inline bool cap(Eigen::Vector3d& xi, double d) {
  const double m2 = xi.squaredNorm();
  if (m2 < d * d * (1.0 - pair::kRejectMargin)) return false;  // surely below: no square root
  const double m = std::sqrt(m2);
  if (m <= d) return false;
  xi *= d / m;
  return true;
}

/// What happens to a spring whose elongation passed d: rescaled onto the cap (slide) or replaced
/// by an unloaded spring (reset). Returns true when it acted.
inline bool at_cap(Eigen::Vector3d& xi, double d, bool reset) {
  if (!reset) return cap(xi, d);
  if (xi.squaredNorm() <= d * d) return false;
  xi.setZero();
  return true;
}

/// What one pair's update did (events and diagnostics).
enum Change : unsigned { kNone = 0, kFormed = 1, kBroken = 2, kCapped = 4 };

/// One pair (docs/interactions.md eqs. 7-11). `in` is the pair's history row at the start of the
/// step (kWidth doubles; `out` may be the same row: everything is read before anything is written). With `Advance`, the springs are carried with the pair and incremented over
/// dt with the pair's velocities, and the row this leaves is written to `out` (every column); else
/// the loads are those of the springs in `in` as given, turned into the current tangent plane, and
/// nothing is written. Returns false when the pair is not bonded (no load).
///
/// Written for speed (docs/benchmarks-dem.md), the same arithmetic as the textbook sequence
/// "rotate_between, rotate_about, project, increment, cap" up to round-off
/// (tests/test_perf_equivalence.cpp keeps that sequence as the reference): the two rotations
/// share c, k and 1/(1 + c) between xi_s and xi_b; the projection onto the tangent plane is folded
/// into the first rotation (exact, see below), so the spin about n needs no projection; cos and
/// sin of the tiny angle come from polynomials; no square root unless a spring is capped; one
/// division per pair.
template <bool Advance>
[[gnu::always_inline]] inline bool update(const double* in, double* out, const Eigen::Vector3d& xi,
                                          const Eigen::Vector3d& xj, double ri, double rj, const Eigen::Vector3d& vi,
                                          const Eigen::Vector3d& vj, const Eigen::Vector3d& wi,
                                          const Eigen::Vector3d& wj, double dt, const Settings& st, Load& load,
                                          unsigned* change = nullptr) {
  const Eigen::Vector3d d = xj - xi;
  const double r2 = d.squaredNorm();
  const double rsum = ri + rj;
  if (pair::surely_beyond(r2, rsum + st.bond_gap) || std::sqrt(r2) - ri - rj >= st.bond_gap) {
    if constexpr (Advance) {
      if (change && in[kBonded] != 0.0) *change = kBroken;
      for (std::size_t k = 0; k < kWidth; ++k) out[k] = 0.0;  // separated: the spring is removed
    }
    return false;
  }
  if (!Advance && in[kBonded] == 0.0) return false;  // a spring exists only once a step created it
  const double r = std::sqrt(r2);
  // One division for 1/r and 1/(ri + rj) (divisions and the square root are the latency of this
  // kernel): t = 1/(r (ri + rj)).
  const double t = 1.0 / (r * rsum);
  const Eigen::Vector3d n = (rsum * t) * d;
  Eigen::Vector3d xs(in[kSlide], in[kSlide + 1], in[kSlide + 2]), xb(in[kBend], in[kBend + 1], in[kBend + 2]);
  // Contact point c on the axis, dividing r in the ratio of the radii (the midpoint for equal
  // spheres): lever arms a_i + a_j = r, so that a rigid-body motion leaves the contact points
  // together and the torques balance the moment of the pair force exactly (eq. 9).
  const double r_over_rsum = r * r * t;
  const double a_i = r_over_rsum * ri, a_j = r_over_rsum * rj;
  const double lever_b = st.bending_lever_rel * 0.5 * rsum;
  const double d_max = st.d_max_rel * rsum;
  if (in[kBonded] == 0.0) {
    // New contact: a spring is created unloaded.
    xs.setZero();
    xb.setZero();
    if (change) *change = kFormed;
  } else {
    // Carry the springs with the pair: the turn of the axis with a projection onto the tangent
    // plane (removes round-off off the plane), then the pair's mean spin about the axis (eq. 10).
    const Eigen::Vector3d n0(in[kNormal], in[kNormal + 1], in[kNormal + 2]);
    const double cb = n0.dot(n);
    Eigen::Vector3d s1, b1;
    if (cb > -1.0 + 1e-12) {  // (the pair axis cannot flip within one step)
      // Rodrigues from n0 to n, then the projection onto the plane normal to n, in one: for v in the
      // plane normal to n0 (k = n0 x n, c = n0.n), P R v = c v - (n.v) n0 + k (k.v)/(1 + c); P k x v =
      // -(n.v)(n0 - c n) is where the n0 term comes from. The identity holds for any v (a component of
      // v along n0 is mapped to n and projected out either way), so the result is exactly P R v.
      const Eigen::Vector3d k = n0.cross(n);
      // 1/(1 + c) = 1/(2 - delta), delta = 1 - c = |n - n0|^2/2: a series while the turn of one step
      // is small (the k (k.v) term it multiplies is itself of order delta |v|), else a division.
      const double delta = 1.0 - cb;
      const double f = delta < 1e-5 ? 0.5 + delta * (0.25 + delta * 0.125) : 1.0 / (1.0 + cb);
      s1 = cb * xs - n.dot(xs) * n0 + (k.dot(xs) * f) * k;
      b1 = cb * xb - n.dot(xb) * n0 + (k.dot(xb) * f) * k;
    } else {
      s1 = xs - n * n.dot(xs);
      b1 = xb - n * n.dot(xb);
    }
    if constexpr (Advance) {
      // The pair's mean spin about its axis (Rodrigues about n for a vector normal to n).
      double c, sn;
      pair::small_angle_cos_sin(dt * 0.5 * (wi + wj).dot(n), c, sn);
      s1 = c * s1 + sn * n.cross(s1);
      b1 = c * b1 + sn * n.cross(b1);
      // Sliding: relative tangential velocity of the contact points (eq. 7).
      const Eigen::Vector3d v_rel = (vj - vi) - (a_i * wi + a_j * wj).cross(n);
      s1 += dt * (v_rel - n * n.dot(v_rel));
      // Bending: relative rotation of the two particles about axes normal to n (eq. 8).
      if (st.bending) b1 += (dt * lever_b) * (wj - wi).cross(n);
      const bool c1 = at_cap(s1, d_max, st.cap_reset);
      const bool c2 = at_cap(b1, d_max, st.cap_reset);
      if (change && (c1 || c2)) *change = kCapped;
    }
    xs = s1;
    xb = b1;
    if constexpr (!Advance) {
      // springs as given: one at its cap is sliding (the diagnostics count it)
      const double lim = d_max * d_max * (1.0 - 1e-9);
      if (change && (xs.squaredNorm() >= lim || xb.squaredNorm() >= lim)) *change = kCapped;
    }
  }
  if constexpr (Advance) {
    for (int a = 0; a < 3; ++a) out[kSlide + a] = xs[a], out[kBend + a] = xb[a], out[kNormal + a] = n[a];
    out[kBonded] = 1.0;
  }
  // Restoring loads (eqs. 9, 11): F_j = -k_t xi_s, F_i = -F_j; torques of F about the contact point;
  // the bending moment is a couple (T_i = -T_j), so it adds no force and no net torque.
  load.f_j = -st.k_t * xs;
  const Eigen::Vector3d nxs = st.k_t * n.cross(xs);  // n x (-F_j)
  load.t_i = a_i * nxs;
  load.t_j = a_j * nxs;
  if (st.bending) {
    const Eigen::Vector3d m = (st.k_t * lever_b) * n.cross(xb);
    load.t_i += m;
    load.t_j -= m;
  }
  return true;
}

/// The elongation rates of a bonded pair in continuous time (the inertia-free integrator carries
/// the springs as state variables: docs/integrators.md §overdamped): the limit dt -> 0 of update<true>,
/// dxi/dt = -n (dn/dt . xi) + (w_mean . n) n x xi + [P_n v_rel] (sliding) or [L Rp (w_j - w_i) x n]
/// (bending), with dn/dt = P_n (v_j - v_i) / r. The first term keeps xi in the tangent plane as the
/// axis turns; the second is the pair's mean spin about its axis (eq. 10). The cap is not applied
/// here: the caller treats it (a slip rate beyond d_max).
inline void rates(const Eigen::Vector3d& xi, const Eigen::Vector3d& xj, double ri, double rj,
                  const Eigen::Vector3d& vi, const Eigen::Vector3d& vj, const Eigen::Vector3d& wi,
                  const Eigen::Vector3d& wj, const Eigen::Vector3d& xs, const Eigen::Vector3d& xb, const Settings& st,
                  Eigen::Vector3d& dxs, Eigen::Vector3d& dxb) {
  const Eigen::Vector3d d = xj - xi;
  const double r = d.norm();
  const Eigen::Vector3d n = d / r;
  const Eigen::Vector3d dv = vj - vi;
  const Eigen::Vector3d ndot = (dv - n * n.dot(dv)) / r;
  const double spin = 0.5 * (wi + wj).dot(n);
  const double a_i = r * ri / (ri + rj), a_j = r * rj / (ri + rj);
  const Eigen::Vector3d v_rel = dv - (a_i * wi + a_j * wj).cross(n);
  dxs = -n * ndot.dot(xs) + spin * n.cross(xs) + (v_rel - n * n.dot(v_rel));
  dxb = -n * ndot.dot(xb) + spin * n.cross(xb);
  if (st.bending) dxb += (st.bending_lever_rel * 0.5 * (ri + rj)) * (wj - wi).cross(n);
}

}  // namespace spring

class TangentialSpring final : public InteractionModel {
 public:
  static void declare(ParamDecl& d);
  TangentialSpring(const Params& p, const Scene& s);

  double cutoff_gap(double ri, double rj) const override;
  double tangential_stiffness() const override { return stiffness_eq_; }
  std::size_t history_width() const override { return spring::kWidth; }
  void bind_history(std::size_t offset) override { offset_ = offset; }
  unsigned hooks() const override { return kHookForce | kHookCommit; }
  void add_forces(const ParticleState& s, const PairView& pairs, ForceAccumulator& acc, const Clock& c) const override;
  void commit(const ParticleState& s, const PairView& pairs, const Tally& t, const Clock& c) override;
  void save(const StateArchive::Scope& a) const override;
  void restore(const StateArchive::Scope& a) override;
  void summary(nlohmann::json& j) const override;

  const spring::Settings& settings() const { return st_; }
  std::size_t bonded() const { return bonded_; }
  std::size_t history_offset() const { return offset_; }

 private:
  spring::Settings st_;
  double stiffness_eq_;
  double radius_ = 0.0;
  std::size_t offset_ = 0;
  std::size_t bonded_ = 0, capped_steps_ = 0, max_bonded_ = 0;  // of accepted steps
};

}  // namespace aggflow::modules
