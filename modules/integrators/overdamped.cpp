#include "modules/integrators/overdamped.hpp"

#include "modules/integrators/block_lu.hpp"
#include "modules/integrators/serial_vector.hpp"

#include "aggflow/error.hpp"
#include "aggflow/system.hpp"
#include "modules/flow/free_draining/free_draining.hpp"
#include "modules/interactions/tangential_spring.hpp"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_spgmr.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <unordered_map>

namespace aggflow::modules {

// State vector y (docs/integrators.md, "overdamped"): the positions (3 per particle), with `inertia`
// the velocities and spins (3 each per particle), then slots of 6 (sliding and bending elongations)
// for the pairs near bonding, plus free slots. Slots are keyed by the pair, so a neighbour rebuild
// changes no index; taking a free slot changes nothing in the
// ODE. The solver restarts only when no slot is free (the table is then compacted), at a
// checkpoint and at the first step.
struct Overdamped::Impl {
  // settings
  double rtol, atol_gap, atol_load, max_step_strain, slip_time_rel, slip_shear_rel, linear_tolerance;
  int max_order, krylov_dim, max_newton, setup_interval;
  long long max_steps;
  bool inertial = false;  // `inertia`: the second-order form (velocities and spins in the state)

  // solver
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr, yout = nullptr, atol = nullptr;
  SUNLinearSolver ls = nullptr;

  bool need_init = true;

  // problem
  System* sys = nullptr;
  const TangentialSpring* spring = nullptr;
  spring::Settings st;
  std::size_t off = 0;
  std::size_t n = 0, cap = 0;
  std::size_t ns = 0;  // first row of the slots: 3 n, or 9 n with inertia
  std::unordered_map<std::uint64_t, std::uint32_t> slot_of;
  std::vector<std::uint32_t> pair_slot;  // slot of each pair of the neighbour list
  std::size_t rebuilds_seen = 0;
  double tau_slip = 0.0;  // s
  double d_max = 0.0, gap_eq = 0.0;
  double spring_scale = 0.0;  // m: the elongation under the drag force scale (tolerances)
  std::vector<double> drag, rot_mobility;  // per particle: zeta, 1/zeta_r (0 without rotation)
  std::vector<Eigen::Vector3d> vel, spn;  // with `inertia`: the velocities and spins of the trial state
  std::vector<double> g_pos, g_rot;        // per particle: the set-up's gamma of the position and spin rows
  std::vector<Eigen::Matrix3d> flow_gradient;

  // scratch (the RHS is called from CVODE with the Impl as user data)
  ParticleState trial;
  ContactHistory h;
  ForceAccumulator acc;
  Motion motion;
  Clock clock;

  // preconditioner: I - gamma J, J of the free-draining right-hand side, reduced onto the
  // positions and spins (precondition_setup) and solved by a block sparse LU (block_lu.hpp)
  JacobianBlocks jac;
  struct SlotJac {
    std::uint32_t i, j;
    std::size_t y;                                // first row of the slot in y
    Eigen::Matrix3d Rv[2];                        // d(sliding rate)/dv of side i, j
    Eigen::Matrix<double, 6, 3> Rw[2];            // d(rates)/dw of side i, j
    Eigen::Matrix<double, 3, 6> Dv[2], Dw[2];     // dv, dw of side i, j by the six elongations
    Eigen::Matrix<double, 6, 6> Ei;               // (I + gamma S)^-1, S the slip beyond the cap
    bool slipping = false;                        // S != 0 (else Ei = I)
    Eigen::Matrix<double, 6, 3> ERv, ERw[2];      // Ei Rv of side j (sliding rows; side i's is -ERv), Ei Rw of i, j
  };
  std::vector<SlotJac> bonded;
  std::vector<JacobianBlocks::Block> kblocks;  // the stiff part of dF/dx (stiff_blocks)
  std::vector<std::pair<std::uint64_t, std::uint32_t>> stiff_order;  // stiff_blocks' scratch: (pair, block)
  std::vector<Eigen::Matrix3d> stiff_diag;
  std::vector<char> stiff_has;
  double setup_gamma = 0.0;                    // the gamma the LU was set up with
  BlockLU lu;                                          // per particle: its position and spin rows
  std::vector<std::pair<std::uint32_t, std::uint32_t>> lu_pairs;  // the pattern of this set-up
  std::vector<BlockLU::Vec> rhs_c;                     // per particle: (x, w) of a solve
  std::vector<Eigen::Matrix<double, 6, 1>> slot_g;  // per bonded slot: E^-1 (r_xi - Rv r_x)
  double free_diag = 1.0;
  bool lu_ok = false;
  long pattern_analyses = 0, lu_refusals = 0;

  // statistics: of the solvers already freed, plus the live one's
  struct Stats {
    long nst = 0, nfe = 0, nni = 0, ncfn = 0, netf = 0, nli = 0, npe = 0;
    void add(void* cv) {
      long v = 0;
      CVodeGetNumSteps(cv, &v), nst += v;
      CVodeGetNumRhsEvals(cv, &v), nfe += v;
      CVodeGetNumNonlinSolvIters(cv, &v), nni += v;
      CVodeGetNumNonlinSolvConvFails(cv, &v), ncfn += v;
      CVodeGetNumErrTestFails(cv, &v), netf += v;
      CVodeGetNumLinIters(cv, &v), nli += v;
      CVodeGetNumPrecEvals(cv, &v), npe += v;
    }
  } done;
  long restarts = 0, overlap_rejections = 0, inner_rebuilds = 0, spring_resets = 0, springs_lost = 0;
  long separations = 0, formations = 0, holds = 0;  // bond_gap events
  static constexpr long kChatterSteps = 20;
  std::vector<long> last_separation;  // per slot: the internal step of its last separation
  std::vector<char> held;             // per slot, until the output time: its bond_gap root held (separated)
  std::vector<int> root_dir, roots_found;  // cap_mode reset, lose
  std::vector<char> lost;                   // per slot: cap_mode lose took its springs (until it separates)

  /// The event at d_max of the springs `passed` (a mask of spring::apply_caps) of slot q: reset makes
  /// them unloaded springs anchored at the current configuration, lose removes both and marks the slot.
  void cap_event(std::size_t q, unsigned passed, double* ys) {
    if (!passed) return;
    double* x = ys + 6 * q;
    Eigen::Map<Eigen::Vector3d> xs(x), xb(x + 3);
    Eigen::Vector3d u, w, s1, b1;
    capped_springs(x, u, w);
    if (st.cap_mode == spring::CapMode::lose) {
      u.setZero(), w.setZero(), lost[q] = 1, ++springs_lost;
    } else {
      if (passed & 1) u.setZero(), ++spring_resets;
      if (passed & 2) w.setZero(), ++spring_resets;
    }
    spring::from_capped(st, u, w, s1, b1);
    xs = s1, xb = b1;
  }

  /// The two springs that d_max caps (spring::to_capped) of a slot's six elongations.
  void capped_springs(const double* x, Eigen::Vector3d& u, Eigen::Vector3d& w) const {
    spring::to_capped(st, Eigen::Vector3d(x[0], x[1], x[2]), Eigen::Vector3d(x[3], x[4], x[5]), u, w);
  }

  /// Roots per slot (cv_roots): with cap_mode reset or lose, the two capped springs reaching d_max;
  /// then the pair's gap crossing bond_gap.
  std::size_t roots_per_slot() const { return st.cap_is_event() ? 3 : 1; }

  /// An event (CVODE stopped at a root), after which the solver continues from the changed state:
  /// - a bonded pair separated beyond bond_gap: its springs go, as the explicit scheme removes them.
  ///   Their force vanishes at once there; stepping over that jump of the right-hand side cost BDF
  ///   rejected steps, most in the stick-slip of F*n = 1, F*t = 100 (docs/integrators.md, "The cap
  ///   and the bond events");
  /// - a pair came within bond_gap: its springs start unloaded, and their rates switch on (a kink);
  /// - cap_mode reset or lose: the springs that reached d_max reset or go.
  void act_on_roots(double t) {
    check(CVodeGetRootInfo(mem, roots_found.data()), "CVodeGetRootInfo");
    double* ys = N_VGetArrayPointer(y) + ns;
    const std::size_t per = roots_per_slot();
    long steps_now = 0;
    CVodeGetNumSteps(mem, &steps_now);
    steps_now += done.nst;
    for (std::size_t q = 0; q < cap; ++q) {
      if (per == 3)
        cap_event(q, unsigned(roots_found[3 * q] != 0) | (unsigned(roots_found[3 * q + 1] != 0) << 1), ys);
      const int crossed = roots_found[per * q + per - 1];
      if (crossed > 0) {
        std::fill(ys + 6 * q, ys + 6 * q + 6, 0.0);
        lost[q] = 0;  // cap_mode lose: a pair that separated may form springs again
        ++separations;
        // A pair that chatters at bond_gap (its springs push it out, the normal bond pulls it
        // back) would stop the solver at every crossing, a few steps apart: when it separates
        // again within kChatterSteps internal steps of its last separation, its root is held at
        // "separated" until the output time, and BDF steps over the rest as without
        // events (the right-hand side decides by the gap either way). Aggregate 1 at F*n = 1,
        // F*t = 100 to its breakage: 70,003 steps without events, 230,420 with every crossing an
        // event (62,013 separations), 43,388 so (docs/integrators.md, "The cap and the bond events").
        if (steps_now - last_separation[q] < kChatterSteps) held[q] = 1, ++holds;
        last_separation[q] = steps_now;
      } else if (crossed < 0) {
        ++formations;
      }
    }
    done.add(mem);  // CVodeReInit zeroes the counters
    // The rest of the state is smooth: start again from a tenth of the last step, not from CVODE's
    // own estimate (which begins orders of magnitude smaller and costs tens of steps to grow).
    if (last_h > 0.0) check(CVodeSetInitStep(mem, 0.1 * last_h), "CVodeSetInitStep");
    check(CVodeReInit(mem, t, y), "CVodeReInit");
  }
  double last_h = 0.0;

  Impl() = default;
  ~Impl() { free_solver(); }

  std::size_t size() const { return ns + 6 * cap; }
  /// With `inertia`: particle i's velocity and spin in a state vector.
  Eigen::Vector3d velocity_in(const double* yv, std::size_t i) const { return Eigen::Vector3d(yv + 3 * (n + i)); }
  Eigen::Vector3d spin_in(const double* yv, std::size_t i) const { return Eigen::Vector3d(yv + 3 * (2 * n + i)); }
  static std::uint64_t key(std::uint32_t i, std::uint32_t j) { return (std::uint64_t(i) << 32) | j; }

  void free_solver() {
    if (mem) done.add(mem), CVodeFree(&mem);
    if (ls) SUNLinSolFree(ls);
    if (y) N_VDestroy(y);
    if (yout) N_VDestroy(yout);
    if (atol) N_VDestroy(atol);
    mem = nullptr, ls = nullptr, y = yout = atol = nullptr;
    if (ctx) SUNContext_Free(&ctx);
    ctx = nullptr;
  }

  // ---- the slot table ----------------------------------------------------------------------
  static constexpr std::uint32_t kNoSlot = 0xffffffffu;
  static constexpr std::uint64_t kNoPair = ~std::uint64_t(0);
  std::vector<std::uint64_t> slot_pair;  // the pair (key) of each slot; kNoPair: free
  std::vector<std::uint32_t> free_slots;
  double slot_margin = 0.0;  // m: pairs this close to bonding get a slot

  double gap(const std::vector<Eigen::Vector3d>& x, const Pair& p) const {
    return (x[p.j] - x[p.i]).norm() - trial.radius[p.i] - trial.radius[p.j];
  }

  /// Slots for the pairs of the neighbour list within slot_margin of bonding at positions x (a pair
  /// keeps its slot once it has one). A free slot holds zero with zero rate, so taking one changes
  /// nothing in the ODE. False when none is left (the solver restarts with a compacted table).
  bool assign_slots(const std::vector<Eigen::Vector3d>& x) {
    const auto& pairs = sys->neighbors().pairs();
    pair_slot.assign(pairs.size(), kNoSlot);
    rebuilds_seen = sys->neighbors().rebuilds();
    if (!spring) return true;
    bool ok = true;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const std::uint64_t kk = key(pairs[k].i, pairs[k].j);
      if (auto it = slot_of.find(kk); it != slot_of.end()) {
        pair_slot[k] = it->second;
      } else if (gap(x, pairs[k]) < st.bond_gap + slot_margin) {
        if (free_slots.empty()) {
          ok = false;
          continue;
        }
        pair_slot[k] = free_slots.back();
        free_slots.pop_back();
        slot_of.emplace(kk, pair_slot[k]);
        slot_pair[pair_slot[k]] = kk;
      }
    }
    return ok;
  }

  /// The state vector of a new table: the positions x, and a slot for each pair of the list within
  /// the margin, with its elongations from `springs_of` (nullptr: none), and free slots for more.
  std::vector<double> compact(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& v,
                              const std::vector<Eigen::Vector3d>& w,
                              const std::function<const double*(std::size_t k)>& springs_of,
                              const std::function<bool(std::size_t k)>& lost_of) {
    const auto& pairs = sys->neighbors().pairs();
    std::vector<std::uint32_t> keep;
    for (std::size_t k = 0; k < pairs.size(); ++k)
      if (spring && gap(x, pairs[k]) < st.bond_gap + slot_margin) keep.push_back(static_cast<std::uint32_t>(k));
    cap = spring ? keep.size() + std::max<std::size_t>(16, keep.size() / 2) : 0;  // no springs: positions only
    std::vector<double> yv(size(), 0.0);
    lost.assign(cap, 0);
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) {
        yv[3 * i + a] = x[i][a];
        if (inertial) yv[3 * (n + i) + a] = v[i][a], yv[3 * (2 * n + i) + a] = w[i][a];
      }
    slot_of.clear();
    slot_pair.assign(cap, kNoPair);
    last_separation.assign(cap, -kChatterSteps), held.assign(cap, 0);
    for (std::size_t q = 0; q < keep.size(); ++q) {
      const std::size_t k = keep[q];
      slot_of.emplace(key(pairs[k].i, pairs[k].j), static_cast<std::uint32_t>(q));
      slot_pair[q] = key(pairs[k].i, pairs[k].j);
      if (const double* src = springs_of(k)) std::copy(src, src + 6, yv.begin() + static_cast<std::ptrdiff_t>(ns + 6 * q));
      lost[q] = lost_of(k);
    }
    free_slots.clear();
    for (std::size_t q = cap; q-- > keep.size();) free_slots.push_back(static_cast<std::uint32_t>(q));
    assign_slots(x);
    return yv;
  }

  /// Restart from the solver's own state at its current step (the table was full).
  void restart_from(const double* yv, double t0) {
    std::vector<Eigen::Vector3d> x(n), v(n), w(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = Eigen::Vector3d(yv[3 * i], yv[3 * i + 1], yv[3 * i + 2]);
      if (inertial) v[i] = velocity_in(yv, i), w[i] = spin_in(yv, i);
    }
    const std::vector<std::uint32_t> old = pair_slot;
    const std::vector<double> ys(yv + ns, yv + size());
    const std::vector<char> old_lost = lost;
    const auto had = [&](std::size_t k) { return k < old.size() && old[k] != kNoSlot; };
    const std::vector<double> y0 = compact(
        x, v, w, [&](std::size_t k) -> const double* { return had(k) ? ys.data() + 6 * std::size_t(old[k]) : nullptr; },
        [&](std::size_t k) { return had(k) && old_lost[old[k]] != 0; });
    start(y0, t0);
  }

  /// Restart from the System's committed state (first step, after a checkpoint).
  void restart_from_system(double t0) {
    const auto row = [&](std::size_t k) { return sys->history().row(k) + off; };
    const std::vector<double> y0 = compact(
        sys->state().x, sys->state().v, sys->state().omega,
        [&](std::size_t k) -> const double* { return row(k)[spring::kBonded] != 0.0 ? row(k) + spring::kSlide : nullptr; },
        [&](std::size_t k) { return row(k)[spring::kBonded] == spring::kSpringLost; });
    start(y0, t0);
  }

  // ---- evaluation ---------------------------------------------------------------------------
  /// Positions and the history of the force evaluation from y: the springs as given, turned into
  /// nothing (the stored axis is the current one), with the springs that d_max caps held at d_max for
  /// the force (a spring beyond it slides at its cap). False when two solid spheres overlap (no pair
  /// law is valid there).
  bool unpack(const double* yv) {
    for (std::size_t i = 0; i < n; ++i) trial.x[i] = Eigen::Vector3d(yv[3 * i], yv[3 * i + 1], yv[3 * i + 2]);
    const auto& pairs = sys->neighbors().pairs();
    h.resize_rows(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const auto i = pairs[k].i, j = pairs[k].j;
      const Eigen::Vector3d d = trial.x[j] - trial.x[i];
      const double r = d.norm();
      if (!(r > trial.radius[i] + trial.radius[j])) return false;
      if (!spring) continue;
      double* row = h.row(k) + off;
      if (pair_slot[k] == kNoSlot) {  // far from bonding: no spring
        for (std::size_t q = 0; q < spring::kWidth; ++q) row[q] = 0.0;
        continue;
      }
      if (lost[pair_slot[k]]) {  // cap_mode lose: in contact without springs
        for (std::size_t q = 0; q < spring::kWidth; ++q) row[q] = 0.0;
        row[spring::kBonded] = spring::kSpringLost;
        continue;
      }
      const double* s = yv + ns + 6 * std::size_t(pair_slot[k]);
      const Eigen::Vector3d nn = d / r;
      Eigen::Vector3d xs(s[0], s[1], s[2]), xb(s[3], s[4], s[5]);
      xs -= nn * nn.dot(xs);
      xb -= nn * nn.dot(xb);
      spring::apply_caps(st, spring::CapMode::slide, xs, xb, d_max);
      for (int a = 0; a < 3; ++a)
        row[spring::kSlide + a] = xs[a], row[spring::kBend + a] = xb[a], row[spring::kNormal + a] = nn[a];
      row[spring::kBonded] = spring::kSpringOn;
    }
    return true;
  }

  /// Velocities at the unpacked trial state (forces, then the flow's mobility).
  void velocities(double t) {
    clock.time = t;
    sys->evaluate_with_history(trial, h, acc, clock, false);
    sys->flow().mobility(trial, acc.gamma, acc.gamma_rot, motion);
  }

  int rhs(double t, const double* yv, double* yd) {
    if (!unpack(yv)) {
      ++overlap_rejections;
      return 1;  // recoverable: CVODE retries with a smaller step
    }
    velocities(t);
    if (inertial) {
      // The explicit scheme's equations of motion (the reference study's eq. 7 as dt -> 0 with alpha = 0;
      // docs/integrators.md, "Inertia"): m dv/dt = F + zeta (u - v), that is, the velocity relaxes to
      // the inertia-free one (the mobility's, u + F/zeta) in the Stokes time m/zeta; the spin alike
      // with I/zeta_r, or I dw/dt = T without rotational drag.
      for (std::size_t i = 0; i < n; ++i) {
        vel[i] = velocity_in(yv, i), spn[i] = spin_in(yv, i);
        Eigen::Map<Eigen::Vector3d>(yd + 3 * i) = vel[i];
        Eigen::Map<Eigen::Vector3d>(yd + 3 * (n + i)) = (drag[i] / trial.mass[i]) * (motion.v[i] - vel[i]);
        Eigen::Map<Eigen::Vector3d>(yd + 3 * (2 * n + i)) =
            rot_mobility[i] > 0.0 ? Eigen::Vector3d((motion.omega[i] - spn[i]) / (rot_mobility[i] * trial.inertia[i]))
                                  : Eigen::Vector3d(acc.gamma_rot[i] / trial.inertia[i]);
      }
    } else {
      for (std::size_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) yd[3 * i + a] = motion.v[i][a];
    }
    if (!spring) {
      std::fill(yd + ns, yd + size(), 0.0);
      return 0;
    }
    const std::vector<Eigen::Vector3d>& v_of = inertial ? vel : motion.v;  // what the springs' rates follow
    const std::vector<Eigen::Vector3d>& w_of = inertial ? spn : motion.omega;
    // Springs that exist nowhere (separated pairs) relax to zero at once: a spring is removed when its
    // pair separates (the explicit scheme zeroes it; a fast decay keeps the right-hand side continuous).
    const double* ys = yv + ns;
    double* ds = yd + ns;
    for (std::size_t q = 0; q < 6 * cap; ++q) ds[q] = -ys[q] / tau_slip;
    const auto& pairs = sys->neighbors().pairs();
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const auto i = pairs[k].i, j = pairs[k].j;
      const double ri = trial.radius[i], rj = trial.radius[j];
      const Eigen::Vector3d d = trial.x[j] - trial.x[i];
      if (pair_slot[k] == kNoSlot || lost[pair_slot[k]] || d.norm() - ri - rj >= st.bond_gap) continue;
      const std::size_t o = 6 * std::size_t(pair_slot[k]);
      const Eigen::Vector3d xs(ys[o], ys[o + 1], ys[o + 2]), xb(ys[o + 3], ys[o + 4], ys[o + 5]);
      Eigen::Vector3d dxs, dxb;
      spring::rates(trial.x[i], trial.x[j], ri, rj, v_of[i], v_of[j], w_of[i], w_of[j], xs, xb, st, dxs, dxb);
      // The cap (docs/integrators.md): beyond d_max a capped spring (spring::to_capped) slips back at
      // the rate (|xi| - d_max)/tau_slip; its force is that of d_max there (unpack), as in the
      // explicit scheme. With cap_mode reset or lose, the elongation passes d_max only until the root
      // function below stops the solver there (the force stays at its cap meanwhile).
      if (!st.cap_is_event()) {
        Eigen::Vector3d u, w;
        spring::to_capped(st, xs, xb, u, w);
        auto slip = [&](const Eigen::Vector3d& xi) -> Eigen::Vector3d {
          const double m = xi.norm();
          return m > d_max ? Eigen::Vector3d(-((m - d_max) / (tau_slip * m)) * xi) : Eigen::Vector3d::Zero();
        };
        Eigen::Vector3d ss, sb;
        spring::from_capped(st, slip(u), slip(w), ss, sb);  // linear: maps the rates too
        dxs += ss, dxb += sb;
      }
      for (int a = 0; a < 3; ++a) ds[o + a] = dxs[a], ds[o + 3 + a] = dxb[a];
    }
    return 0;
  }

  // ---- preconditioner ----------------------------------------------------------------------
  /// P = I - gamma J with J the Jacobian of the free-draining right-hand side (exact for
  /// `free_draining`; for `rpy` its self terms, GMRES accounts for the rest), in four blocks:
  ///   dv/dx   = du/dx + (1/zeta) dF/dx = A         (the central laws' analytic stiffness)
  ///   dv/dxi  = (1/zeta) dF/dxi = Dv               (a spring's force on its two particles)
  ///   dxi'/dx = Rv A                               (neighbours' normal forces turn into sliding)
  ///   dxi'/dxi = Rv Dv + Rw Dw - S                 (springs sharing a particle, slip beyond the cap)
  /// The springs' rates are linear in the velocities v and spins w (spring::rates: Rv, Rw), the
  /// spins' dependence on the elongations is Dw, and the slip S is per slot. Of the terms of order
  /// |xi| (the carrying of xi with the turning axis) the sliding rows keep theirs in Rv; the
  /// springs' torques' dependence on x is left out.
  /// Because the spring rows are Rv times the position rows plus a per-slot part, P is solved
  /// exactly through a matrix on the positions and spins only (6 n unknowns instead of
  /// 3 n + 6 bonds; precondition_solve): with E = I + gamma S, g = E^-1 (r_xi - Rv r_x) and
  /// z_w = gamma Dw z_xi,
  ///   [ I - gamma (A + Dv E^-1 Rv)   -gamma Dv E^-1 Rw  ] [z_x]   [r_x + gamma Dv g]
  ///   [ -gamma Dw E^-1 Rv        I - gamma Dw E^-1 Rw   ] [z_w] = [    gamma Dw g  ]
  ///   z_xi = g + E^-1 (Rv z_x + Rw z_w).
  /// Its pattern is that of the contacts, where the full P had the bonds' two-neighbour coupling
  /// (docs/integrators.md, "Solver"). Factored once per set-up (sparse LU).
  /// The stiff part of dF/dx for the preconditioner: the pairs within the slot margin of bonding
  /// (contacts and near-contacts; a pair at a gap of 0.02 Rp is about 1e-4 as stiff as a contact), the
  /// laws of one pair summed, and the diagonal blocks as minus the sum of a row's off-diagonal ones
  /// (pair forces depend on differences of positions only). The pattern then follows the contacts.
  void stiff_blocks() {
    // Sorted by pair, then by block (the laws' order), with scratch kept between set-ups: a hash
    // map here allocated a node per pair and set-up.
    stiff_order.clear();
    for (std::uint32_t b = 0; b < jac.blocks.size(); ++b) {
      const auto& B = jac.blocks[b];
      if (B.row == B.col) continue;
      const double g = (trial.x[B.col] - trial.x[B.row]).norm() - trial.radius[B.row] - trial.radius[B.col];
      if (g < st.bond_gap + slot_margin) stiff_order.emplace_back(key(B.row, B.col), b);
    }
    std::sort(stiff_order.begin(), stiff_order.end());
    kblocks.clear();
    stiff_diag.assign(n, Eigen::Matrix3d::Zero());
    stiff_has.assign(n, 0);
    for (std::size_t q = 0; q < stiff_order.size(); ++q) {
      const auto& B = jac.blocks[stiff_order[q].second];
      if (q > 0 && stiff_order[q].first == stiff_order[q - 1].first) kblocks.back().m += B.m;
      else kblocks.push_back({B.row, B.col, B.m});
      stiff_diag[B.row] -= B.m;
      stiff_has[B.row] = 1;
    }
    for (std::uint32_t i = 0; i < n; ++i)
      if (stiff_has[i]) kblocks.push_back({i, i, stiff_diag[i]});
  }

  int precondition_setup(double t, const double* yv, int* jcur, double gamma) {
    if (!unpack(yv)) return 1;
    clock.time = t;
    // The Jacobian afresh at every set-up, also when CVODE offers to reuse it (jok): the contacts'
    // stiffness changes steeply with the gap, and a stale one cost 1.6x the Krylov iterations on the
    // reference case; the analytic blocks are cheap beside the factorization.
    jac.blocks.clear();
    sys->position_jacobian(trial, h, clock, jac, 1e-7, false, true);
    stiff_blocks();
    *jcur = 1;
    const std::size_t nx = ns;
    setup_gamma = gamma;
    // With inertia the velocities and spins are eliminated too (docs/integrators.md, "Inertia"): the
    // reduced matrix is the inertia-free one with gamma' = gamma c/(1 + c) in a particle's position
    // rows, c = gamma zeta/m, and alike in its spin rows with c = gamma zeta_r/I.
    g_pos.assign(n, gamma), g_rot.assign(n, gamma);
    if (inertial)
      for (std::size_t i = 0; i < n; ++i) {
        const double c = gamma * drag[i] / trial.mass[i];
        g_pos[i] = gamma * c / (1.0 + c);
        if (rot_mobility[i] > 0.0) {
          const double cr = gamma / (rot_mobility[i] * trial.inertia[i]);
          g_rot[i] = gamma * cr / (1.0 + cr);
        }
      }
    bonded.clear();
    if (spring) {
      // Every bonded slot: dxi'/d(v_i, v_j, w_i, w_j) (R) and d(v, w of i, j)/dxi (D), per side.
      const auto& pairs = sys->neighbors().pairs();
      const double* ys = yv + nx;
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        const auto i = pairs[k].i, j = pairs[k].j;
        const double ri = trial.radius[i], rj = trial.radius[j];
        const Eigen::Vector3d d = trial.x[j] - trial.x[i];
        const double r = d.norm();
        if (pair_slot[k] == kNoSlot || lost[pair_slot[k]] || r - ri - rj >= st.bond_gap) continue;
        SlotJac& s = bonded.emplace_back();  // in place: a slot is about 1.7 kB
        s.i = i, s.j = j, s.y = nx + 6 * std::size_t(pair_slot[k]);
        const Eigen::Vector3d nn = d / r;
        const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - nn * nn.transpose();
        Eigen::Matrix3d N;
        N << 0, -nn.z(), nn.y(), nn.z(), 0, -nn.x(), -nn.y(), nn.x(), 0;  // N w = n x w
        double ai, aj;
        spring::sliding_levers(st, r / (ri + rj), ri, rj, ai, aj);
        const double L = st.bending ? st.bending_lever_rel * 0.5 * (ri + rj) : 0.0;
        // d(force elongation)/d(state elongation): the projection, and the cap's (unpack), per
        // capped spring (spring::to_capped, the matrix B), then in the state's (xi_s, xi_b): B^-1 C B
        Eigen::Matrix<double, 6, 6> C6 = Eigen::Matrix<double, 6, 6>::Zero(), S6 = C6;
        {
          Eigen::Vector3d z0[2];
          capped_springs(ys + (s.y - nx), z0[0], z0[1]);
          for (int b = 0; b < 2; ++b) {
            const Eigen::Vector3d xi = P * z0[b];
            const double mag = xi.norm();
            Eigen::Matrix3d Cb = P;
            if (mag > d_max) {
              const Eigen::Vector3d e = xi / mag;
              Cb = (d_max / mag) * (Eigen::Matrix3d::Identity() - e * e.transpose()) * P;
            }
            C6.block<3, 3>(3 * b, 3 * b) = Cb;
            // the slip beyond the cap, -(|xi| - d_max)/(tau |xi|) xi, differentiated (zero below it)
            if (const double m0 = z0[b].norm(); m0 > d_max && !st.cap_is_event()) {
              s.slipping = true;
              const Eigen::Vector3d e0 = z0[b] / m0;
              S6.block<3, 3>(3 * b, 3 * b) =
                  ((1.0 - d_max / m0) * Eigen::Matrix3d::Identity() + (d_max / m0) * e0 * e0.transpose()) / tau_slip;
            }
          }
          if (st.form == spring::Form::two_spring) {
            const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
            Eigen::Matrix<double, 6, 6> B, Bi;
            B << I, -0.5 * I, -I, -0.5 * I;
            Bi << 0.5 * I, -0.5 * I, -I, -I;
            C6 = Bi * C6 * B;
            S6 = Bi * S6 * B;
          }
          // I + gamma S (S >= 0: never singular); I for a spring within its cap, as most are
          double rc = 0.0;
          if (s.slipping) BlockLU::invert(Eigen::Matrix<double, 6, 6>::Identity() + gamma * S6, s.Ei, rc);
          else s.Ei.setIdentity();
        }
        // R: rows (sliding 0-2, bending 3-5) by the velocity (v) or spin (w) of side 0 (i), 1 (j)
        // (spring::rates). Of the carrying of the elongations with the turning axis, -n (ndot . xi)
        // with ndot = P (v_j - v_i)/r, and the spin term 0.5 (w_i + w_j).n (n x xi), both of order
        // |xi|/r beside the sliding term, the sliding rows keep both and the bending rows the spin's
        // only: their carrying term would couple them to the neighbours' contact stiffness (through
        // v), which gave GMRES 6 % fewer iterations on the reference case but cost more in fill.
        {
          const double* sv = ys + (s.y - nx);
          const Eigen::Vector3d xs(sv[0], sv[1], sv[2]), xb(sv[3], sv[4], sv[5]);
          s.Rv[1] = P - nn * (P * xs).transpose() / r;
          s.Rv[0] = -s.Rv[1];
          Eigen::Matrix<double, 6, 3> spin;
          spin.topRows<3>() = 0.5 * nn.cross(xs) * nn.transpose();
          spin.bottomRows<3>() = 0.5 * nn.cross(xb) * nn.transpose();
          s.Rw[0].topRows<3>() = ai * N, s.Rw[1].topRows<3>() = aj * N;
          s.Rw[0].bottomRows<3>() = L * N, s.Rw[1].bottomRows<3>() = -L * N;
          s.Rw[0] += spin, s.Rw[1] += spin;
        }
        // D: v and w of side 0, 1 by the slot's six elongations (the loads' coefficients,
        // docs/interactions.md eqs. 9, 11, 11b, 11c)
        const spring::LoadCoefficients lc = spring::load_coefficients(st, ai, aj, ri + rj);
        const Eigen::Matrix<double, 3, 6> Cs = C6.topRows<3>(), Cb = C6.bottomRows<3>();
        s.Dv[0] = (-lc.f_s / drag[i]) * Cs;
        s.Dv[1] = (lc.f_s / drag[j]) * Cs;
        s.Dw[0] = rot_mobility[i] * N * (lc.ti_s * Cs + (st.bending ? lc.ti_b : 0.0) * Cb);
        s.Dw[1] = rot_mobility[j] * N * (lc.tj_s * Cs + (st.bending ? lc.tj_b : 0.0) * Cb);
        // Rv of side i is -Rv of side j, so E^-1 Rv is kept for side j only; within the cap, E = I
        if (s.slipping) {
          s.ERv = s.Ei.leftCols<3>() * s.Rv[1];
          for (int b = 0; b < 2; ++b) s.ERw[b] = s.Ei * s.Rw[b];
        } else {
          s.ERv << s.Rv[1], Eigen::Matrix3d::Zero();
          for (int b = 0; b < 2; ++b) s.ERw[b] = s.Rw[b];
        }
      }
    }
    // The pattern: the stiff pairs and the bonded ones. While it stays, so do the order and the fill.
    lu_pairs.clear();
    for (const auto& B : kblocks)
      if (B.row != B.col) lu_pairs.emplace_back(B.row, B.col);
    for (const SlotJac& sj : bonded) lu_pairs.emplace_back(sj.i, sj.j);
    if (!lu.same_pattern(n, lu_pairs)) {
      lu.analyse(n, lu_pairs);
      ++pattern_analyses;
    } else {
      lu.set_zero();
    }
    // Block (i, j) holds the rows of particle i's position (0-2) and spin (3-5) by the columns of j's.
    const auto add = [&](std::uint32_t i, int ri, std::uint32_t j, int cj, const Eigen::Matrix3d& m, double c) {
      lu.block(i, j).block<3, 3>(3 * ri, 3 * cj) += c * m;
    };
    for (std::uint32_t i = 0; i < n; ++i) {
      lu.block(i, i).diagonal().setOnes();  // without springs the spin rows stay the identity
      add(i, 0, i, 0, flow_gradient[i], -g_pos[i]);
    }
    for (const auto& B : kblocks) add(B.row, 0, B.col, 0, B.m, -g_pos[B.row] / drag[B.row]);  // dv/dx
    for (const SlotJac& sj : bonded) {
      // The slot's part of the reduced matrix: -gamma (Dv; Dw) E^-1 (Rv, Rw), side by side
      // (side i's E^-1 Rv is minus side j's; within the cap E^-1 Rv has no bending rows)
      const std::uint32_t side_p[2] = {sj.i, sj.j};
      for (int a = 0; a < 2; ++a) {
        const Eigen::Matrix3d xv = sj.slipping ? Eigen::Matrix3d(sj.Dv[a] * sj.ERv)
                                               : Eigen::Matrix3d(sj.Dv[a].leftCols<3>() * sj.Rv[1]);
        const Eigen::Matrix3d wv = sj.slipping ? Eigen::Matrix3d(sj.Dw[a] * sj.ERv)
                                               : Eigen::Matrix3d(sj.Dw[a].leftCols<3>() * sj.Rv[1]);
        const double gp = g_pos[side_p[a]], gr = g_rot[side_p[a]];
        add(side_p[a], 0, sj.j, 0, xv, -gp), add(side_p[a], 0, sj.i, 0, xv, gp);
        add(side_p[a], 1, sj.j, 0, wv, -gr), add(side_p[a], 1, sj.i, 0, wv, gr);
        for (int b = 0; b < 2; ++b) {
          add(side_p[a], 0, side_p[b], 1, sj.Dv[a] * sj.ERw[b], -gp);
          add(side_p[a], 1, side_p[b], 1, sj.Dw[a] * sj.ERw[b], -gr);
        }
      }
    }
    // Slots without a spring (free, or separated pairs) relax with 1/tau_slip: solved outside the LU.
    free_diag = 1.0 + gamma / tau_slip;
    lu_ok = lu.factor();
    if (!lu_ok) ++lu_refusals;  // an ill-conditioned pivot block: CVODE retries with a smaller step
    return lu_ok ? 0 : 1;
  }

  /// One solve of P z = r through the reduced matrix (precondition_setup). Applied on the right, so
  /// that GMRES minimises the true residual (on the left, an earlier preconditioner that left out
  /// the springs' coupling let Newton converge to a wrong state).
  int precondition_solve(const double* r, double* z) {
    if (!lu_ok) return 1;
    using V3 = Eigen::Map<const Eigen::Vector3d>;
    using V6 = Eigen::Matrix<double, 6, 1>;
    // unbonded slots: their own decay; positions and spins: the LU
    for (std::size_t q = ns; q < size(); ++q) z[q] = r[q] / free_diag;
    rhs_c.resize(n);
    if (inertial) {
      // the velocity and spin rows' residuals enter as gamma' / c = gamma / (1 + c) times them
      // (precondition_setup; without rotation the spin rows are the identity)
      for (std::size_t i = 0; i < n; ++i)
        rhs_c[i] << V3(r + 3 * i) + (g_pos[i] * trial.mass[i] / (drag[i] * setup_gamma)) * V3(r + 3 * (n + i)),
            (rot_mobility[i] > 0.0 ? g_rot[i] * rot_mobility[i] * trial.inertia[i] / setup_gamma : setup_gamma) *
                V3(r + 3 * (2 * n + i));
    } else {
      for (std::size_t i = 0; i < n; ++i) rhs_c[i] << V3(r + 3 * i), Eigen::Vector3d::Zero();
    }
    slot_g.resize(bonded.size());
    for (std::size_t b = 0; b < bonded.size(); ++b) {
      const SlotJac& s = bonded[b];
      V6 t = Eigen::Map<const V6>(r + s.y);
      t.head<3>() -= s.Rv[1] * (V3(r + 3 * s.j) - V3(r + 3 * s.i));  // Rv of side i is -Rv of side j
      slot_g[b] = s.slipping ? V6(s.Ei * t) : t;
      const std::uint32_t side_p[2] = {s.i, s.j};
      for (int a = 0; a < 2; ++a) {
        rhs_c[side_p[a]].head<3>() += g_pos[side_p[a]] * (s.Dv[a] * slot_g[b]);
        rhs_c[side_p[a]].tail<3>() += g_rot[side_p[a]] * (s.Dw[a] * slot_g[b]);
      }
    }
    lu.solve(rhs_c);
    for (std::size_t i = 0; i < n; ++i) Eigen::Map<Eigen::Vector3d>(z + 3 * i) = rhs_c[i].head<3>();
    if (inertial)  // the position rows give the velocities' increments, the reduced spin unknowns the spins'
      for (std::size_t i = 0; i < n; ++i) {
        Eigen::Map<Eigen::Vector3d>(z + 3 * (n + i)) = (rhs_c[i].head<3>() - V3(r + 3 * i)) / setup_gamma;
        Eigen::Map<Eigen::Vector3d>(z + 3 * (2 * n + i)) = rhs_c[i].tail<3>() / setup_gamma;
      }
    for (std::size_t b = 0; b < bonded.size(); ++b) {
      const SlotJac& s = bonded[b];
      const Eigen::Vector3d dx = rhs_c[s.j].head<3>() - rhs_c[s.i].head<3>();
      Eigen::Map<V6> zs(z + s.y);
      zs = slot_g[b] + s.ERw[0] * rhs_c[s.i].tail<3>() + s.ERw[1] * rhs_c[s.j].tail<3>();
      if (s.slipping) zs += s.ERv * dx;
      else zs.head<3>() += s.Rv[1] * dx;
    }
    return 0;
  }

  // ---- set-up ------------------------------------------------------------------------------
  void check(int flag, const char* what) const {
    if (flag < 0) throw NumericalError(fmt::format("integrator 'overdamped': {} failed (SUNDIALS flag {})", what, flag));
  }

  /// A new solver from state y0 at t0.
  void start(const std::vector<double>& y0, double t0) {
    free_solver();
    ++restarts;
    check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
    const std::size_t m = size();
    y = new_serial_vector(static_cast<sunindextype>(m), ctx);  // optimised operations
    yout = N_VClone(y);
    atol = N_VClone(y);
    double* yv = N_VGetArrayPointer(y);
    double* av = N_VGetArrayPointer(atol);
    std::copy(y0.begin(), y0.end(), yv);
    // cap_mode reset or lose: a spring that starts at its cap (a committed state taken just as it
    // reached d_max) resets or goes now; the root function would not see it cross.
    if (spring && st.cap_is_event())
      for (std::size_t q = 0; q < cap; ++q) {
        Eigen::Vector3d u, w;
        capped_springs(yv + ns + 6 * q, u, w);
        const double lim = d_max * d_max * (1.0 - 1e-9);
        cap_event(q, unsigned(u.squaredNorm() >= lim) | (unsigned(w.squaredNorm() >= lim) << 1), yv + ns);
      }
    // Absolute tolerances in the units that matter: the equilibrium gap for positions, d_max for
    // elongations (a tolerance relative to absolute positions would allow errors of the size of the
    // gap far from the origin).
    for (std::size_t q = 0; q < m; ++q) av[q] = q < 3 * n ? atol_gap * gap_eq : atol_load * spring_scale;
    // With inertia, a velocity error dv moves the particle by dv m/zeta before it has relaxed, and a
    // spin error turns its surface by dw Rp I/zeta_r: tolerances that give the positions' there.
    if (inertial)
      for (std::size_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) {
          av[3 * (n + i) + a] = atol_gap * gap_eq * drag[i] / trial.mass[i];
          // (without rotational drag the spins do not change: the Stokes time stands in for I/zeta_r)
          const double t_rot = rot_mobility[i] > 0.0 ? rot_mobility[i] * trial.inertia[i] : trial.mass[i] / drag[i];
          av[3 * (2 * n + i) + a] = atol_gap * gap_eq / (t_rot * trial.radius[i]);
        }
    mem = CVodeCreate(CV_BDF, ctx);
    if (!mem) throw NumericalError("integrator 'overdamped': CVodeCreate failed");
    check(CVodeInit(mem, &Impl::cv_rhs, t0, y), "CVodeInit");
    check(CVodeSVtolerances(mem, rtol, atol), "CVodeSVtolerances");
    check(CVodeSetUserData(mem, this), "CVodeSetUserData");
    // With inertia a contact is a lightly damped oscillator (stiffness k against the Stokes drag:
    // zeta^2 << 4 m k), whose eigenvalues lie near the imaginary axis, where BDF of order 3-5 is not
    // stable: they held the step at the ringing's time scale (235,451 steps for strain 0.2 of the
    // reference case, against 4,030 at order 2, which is A-stable and damps it).
    check(CVodeSetMaxOrd(mem, inertial ? std::min(max_order, 2) : max_order), "CVodeSetMaxOrd");
    check(CVodeSetMaxNumSteps(mem, max_steps), "CVodeSetMaxNumSteps");
    check(CVodeSetMaxErrTestFails(mem, 20), "CVodeSetMaxErrTestFails");
    check(CVodeSetMaxConvFails(mem, 50), "CVodeSetMaxConvFails");
    check(CVodeSetMaxNonlinIters(mem, max_newton), "CVodeSetMaxNonlinIters");
    if (const double g = clock.shear_rate; g > 0.0 && max_step_strain > 0.0)
      check(CVodeSetMaxStep(mem, max_step_strain / g), "CVodeSetMaxStep");
    CVodeSetErrHandlerFn(mem, &Impl::cv_silent, nullptr);  // failures become NumericalError below
    ls = SUNLinSol_SPGMR(y, SUN_PREC_RIGHT, krylov_dim, ctx);
    if (!ls) throw NumericalError("integrator 'overdamped': SUNLinSol_SPGMR failed");
    // The contacts' stiffness changes steeply with the gap: a set-up every 2 steps instead of CVODE's
    // 20 cost the reference case's first revolution 28 % less (6,788 steps, 52 Newton failures against
    // 8,681 and 197); it costs the stick-slip of F*n = 1, F*t = 100 15 % more (docs/integrators.md).
    check(CVodeSetLSetupFrequency(mem, setup_interval), "CVodeSetLSetupFrequency");
    check(CVodeSetLinearSolver(mem, ls, nullptr), "CVodeSetLinearSolver");
    check(CVodeSetPreconditioner(mem, &Impl::cv_psetup, &Impl::cv_psolve), "CVodeSetPreconditioner");
    // GMRES stops at linear_tolerance times the Newton iteration's own tolerance (CVODE's epslin,
    // 0.05 by default there). The preconditioner is nearly the Newton matrix, so one Krylov
    // iteration mostly suffices and a tighter solve buys no faster Newton convergence: 0.5 cost the
    // reference case's first revolution 12 % fewer instructions (docs/integrators.md, "Solver").
    check(CVodeSetEpsLin(mem, linear_tolerance), "CVodeSetEpsLin");
    if (spring && cap > 0) {
      const std::size_t per = roots_per_slot();
      check(CVodeRootInit(mem, static_cast<int>(per * cap), &Impl::cv_roots), "CVodeRootInit");
      // a spring reaching d_max: g falling through zero; a pair crossing bond_gap: either way
      root_dir.assign(per * cap, -1);
      for (std::size_t q = 0; q < cap; ++q) root_dir[per * q + per - 1] = 0;
      check(CVodeSetRootDirection(mem, root_dir.data()), "CVodeSetRootDirection");
      check(CVodeSetNoInactiveRootWarn(mem), "CVodeSetNoInactiveRootWarn");
      roots_found.assign(per * cap, 0);
    }
    need_init = false;
  }

  static int cv_rhs(double t, N_Vector yv, N_Vector yd, void* ud) {
    return static_cast<Impl*>(ud)->rhs(t, N_VGetArrayPointer(yv), N_VGetArrayPointer(yd));
  }
  static int cv_psetup(double t, N_Vector yv, N_Vector, int /*jok*/, int* jcur, double gamma, void* ud) {
    return static_cast<Impl*>(ud)->precondition_setup(t, N_VGetArrayPointer(yv), jcur, gamma);
  }
  static int cv_psolve(double, N_Vector, N_Vector, N_Vector r, N_Vector z, double, double, int, void* ud) {
    return static_cast<Impl*>(ud)->precondition_solve(N_VGetArrayPointer(r), N_VGetArrayPointer(z));
  }
  static void cv_silent(int, const char*, const char*, char*, void*) {}
  /// Per slot: with cap_mode reset or lose, g = d_max^2 - |xi|^2 for each capped spring
  /// (spring::to_capped), where CVODE locates a spring reaching d_max (a free slot holds zero, a
  /// removed spring decays: neither reaches it); then g = gap - bond_gap of the slot's pair (a free
  /// slot: bond_gap), whose zero is where the pair's springs go or start.
  static int cv_roots(double, N_Vector yn, double* g, void* ud) {
    const Impl& m = *static_cast<Impl*>(ud);
    const double* yv = N_VGetArrayPointer(yn);
    const double* ys = yv + m.ns;
    const std::size_t per = m.roots_per_slot();
    for (std::size_t q = 0; q < m.cap; ++q) {
      if (per == 3) {
        Eigen::Vector3d u, w;
        m.capped_springs(ys + 6 * q, u, w);
        g[3 * q] = m.d_max * m.d_max - u.squaredNorm();
        g[3 * q + 1] = m.d_max * m.d_max - w.squaredNorm();
      }
      double beyond = m.st.bond_gap;  // the gap beyond bond_gap; free or held: "separated"
      if (const std::uint64_t k = m.slot_pair[q]; !m.held[q] && k != kNoPair) {
        const std::size_t i = k >> 32, j = k & 0xffffffffu;
        const Eigen::Vector3d d(yv[3 * j] - yv[3 * i], yv[3 * j + 1] - yv[3 * i + 1], yv[3 * j + 2] - yv[3 * i + 2]);
        beyond = d.norm() - m.trial.radius[i] - m.trial.radius[j] - m.st.bond_gap;
      }
      g[per * q + per - 1] = beyond;
    }
    return 0;
  }

  void first_use(System& s) {
    sys = &s;
    const ParticleState& ps = s.state();
    n = ps.size();
    trial = ps;
    h = s.history();
    clock = s.clock();
    const FlowModel& flow = s.flow();
    if (!flow.has_mobility())
      throw ConfigError("integrator", "integrator 'overdamped' needs a flow that gives velocities from forces (a mobility: "
                                      "free_draining, rpy); this flow has none; use semi_implicit");
    // With inertia the velocity relaxes to the mobility's in the Stokes time m/zeta: the explicit
    // scheme's equations for free draining. With a mobility that couples the particles (rpy) that
    // relaxation is not the fluid's, so it is refused rather than approximated.
    if (inertial && !dynamic_cast<const FreeDraining*>(&flow))
      throw ConfigError("integrator", "integrator 'overdamped' with inertia: true needs flow free_draining (with rpy "
                                      "the relaxation to the mobility's velocities is not the fluid's); set inertia: false");
    ns = (inertial ? 9 : 3) * n;
    vel.assign(n, Eigen::Vector3d::Zero()), spn.assign(n, Eigen::Vector3d::Zero());
    if (inertial)
      for (std::size_t i = 0; i < n; ++i)
        if (!(trial.mass[i] > 0.0) || !(trial.inertia[i] > 0.0))
          throw ConfigError("integrator", "integrator 'overdamped' with inertia: true needs particles with mass "
                                          "(particles.density_kg_m3 > 0)");
    spring = nullptr;
    std::size_t spring_width = 0;
    for (const auto* m : s.scene().interactions) {
      if (const auto* t = dynamic_cast<const TangentialSpring*>(m)) {
        if (spring) throw ConfigError("integrator", "integrator 'overdamped' supports one tangential_spring, not two");
        spring = t;
        spring_width = t->history_width();
      }
    }
    if (s.history().width() != spring_width)
      throw ConfigError("integrator", "integrator 'overdamped' carries the contact history of tangential_spring only; "
                                      "another interaction keeps per-pair history");
    const double rp = s.scene().physics.particle_radius;
    drag.resize(n), rot_mobility.resize(n), flow_gradient.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      drag[i] = flow.drag_coefficient(ps.radius[i]);
      if (!(drag[i] > 0.0))
        throw ConfigError("integrator", "integrator 'overdamped' needs a flow with drag (drag_coefficient > 0)");
      const double zr = flow.rotational_drag_coefficient(ps.radius[i]);
      rot_mobility[i] = zr > 0.0 ? 1.0 / zr : 0.0;
      // du/dx of the undisturbed flow by central differences about the origin (exact for the linear
      // shear; it only enters the preconditioner). Independent of the state, so that a resumed run
      // preconditions exactly as the uninterrupted one.
      const double dx = ps.radius[i];
      for (int a = 0; a < 3; ++a) {
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        e[a] = dx;
        flow_gradient[i].col(a) = (flow.undisturbed_velocity(e) - flow.undisturbed_velocity(-e)) / (2 * dx);
      }
    }
    gap_eq = 0.01 * rp;
    if (auto c = s.scene().find_contact_distance(rp, rp)) gap_eq = std::max(1e-6 * rp, *c - 2.0 * rp);
    if (spring) {
      st = spring->settings();
      off = spring->history_offset();
      d_max = st.d_max_rel * 2.0 * rp;
    slot_margin = std::max(10.0 * st.bond_gap, 0.02 * rp);
      // tau_slip: a fraction of the time in which a spring loads to d_max against the drag, and at
      // most a fraction of the time in which the shear carries a particle by d_max. A spring sliding
      // at v stands tau_slip v beyond d_max and keeps its full force that much longer when the motion
      // reverses; the second bound keeps that excess a fixed share of d_max where the springs are weak
      // against the flow (small F*t), and both depend on force ratios only (docs/integrators.md, "The
      // cap and the bond events").
      const double g = s.clock().shear_rate;
      tau_slip = slip_time_rel * drag[0] / st.k_t;
      // (at the study's reference ratio F*t = 0.1 the two are equal at the defaults: a tie goes to
      // the first, so that rounding does not pick between them differently at each shear rate)
      if (const double shear = g > 0.0 ? slip_shear_rel * d_max / (g * rp) : tau_slip; shear < tau_slip * (1.0 - 1e-9))
        tau_slip = shear;
      // A spring's error matters through its force: scale its tolerance by the elongation that the
      // drag force scale zeta gamma-dot Rp produces (stiff springs need finer elongations).
      spring_scale = g > 0.0 ? std::min(d_max, drag[0] * g * rp / st.k_t) : d_max;
    } else {
      d_max = rp, tau_slip = 1.0, spring_scale = rp;
    }
  }
};

void Overdamped::declare(ParamDecl& d) {
  d.real("output_step_strain", 0.01, "1",
         "run.dt_s when the config does not give it, as a strain (the output step; the internal steps adapt)")
      .positive();
  d.real("rtol", 1e-10, "1", "relative tolerance of the error control (CVODE reltol)").non_negative().max(0.1);
  d.real("atol_position_rel_gap", 3e-4, "1",
         "absolute tolerance of the positions as a fraction of the equilibrium surface gap")
      .positive();
  d.real("atol_spring_rel_load", 1e-4, "1",
         "absolute tolerance of the spring elongations as a fraction of the elongation under the drag force "
         "scale, zeta gamma-dot Rp / k_t (at most d_max; d_max without shear)")
      .positive();
  d.real("max_step_strain", 0.05, "1", "largest internal step, in units of strain (keeps the neighbour list valid)")
      .positive();
  d.real("slip_time_rel", 0.01, "1",
         "relaxation time of a spring beyond d_max (and of a removed spring) as a fraction of zeta/k_t")
      .positive().max(1.0);
  d.real("slip_shear_rel", 5e-3, "1",
         "the same relaxation time at most this fraction of d_max / (gamma-dot Rp), the time in which the shear "
         "carries a particle by d_max (no bound without shear)")
      .positive().max(1.0);
  d.integer("max_order", 5, "largest BDF order (1-5)").min(1).max(5);
  d.integer("max_newton_iterations", 3, "most Newton iterations of one step before it is retried smaller").min(1).max(50);
  d.integer("setup_interval_steps", 2,
            "most internal steps between set-ups of the preconditioner (CVODE's msbp, whose own default is 20)")
      .min(1).max(1000);
  d.integer("krylov_dim", 10, "largest Krylov subspace of the GMRES linear solver").min(1).max(200);
  d.real("linear_tolerance", 0.5, "1",
         "tolerance of the GMRES solve as a fraction of the Newton iteration's (CVODE's epslin, whose own default "
         "is 0.05)")
      .positive().max(1.0);
  d.integer("max_steps", 1000000, "most internal steps within one output step (run.dt_s)").min(1);
  d.boolean("inertia", false,
            "keep the particles' inertia: velocities and spins in the state, relaxing to the inertia-free ones in "
            "the Stokes times m/zeta and I/zeta_r (the explicit scheme's equations; flow free_draining only)");
}

Overdamped::Overdamped(const Params& p, const Scene&) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.rtol = p.real("rtol");
  output_step_strain_ = p.real("output_step_strain");
  m.atol_gap = p.real("atol_position_rel_gap");
  m.atol_load = p.real("atol_spring_rel_load");
  m.max_step_strain = p.real("max_step_strain");
  m.slip_time_rel = p.real("slip_time_rel");
  m.slip_shear_rel = p.real("slip_shear_rel");
  m.max_order = static_cast<int>(p.integer("max_order"));
  m.krylov_dim = static_cast<int>(p.integer("krylov_dim"));
  m.linear_tolerance = p.real("linear_tolerance");
  m.setup_interval = static_cast<int>(p.integer("setup_interval_steps"));
  m.max_newton = static_cast<int>(p.integer("max_newton_iterations"));
  m.max_steps = p.integer("max_steps");
  m.inertial = p.boolean("inertia");
}

Overdamped::~Overdamped() = default;

double Overdamped::advance(System& sys) {
  Impl& m = *impl_;
  if (!m.sys || m.n != sys.state().size()) m.first_use(sys);
  m.clock = sys.clock();
  const double t0 = sys.clock().time, dt = sys.clock().dt, t_out = t0 + dt;
  if (m.need_init || !m.mem) {
    m.restart_from_system(t0);
  } else if (sys.neighbors().rebuilds() != m.rebuilds_seen) {
    // The list was rebuilt at the last commit: slots for its pairs, from the solver's own state
    // (it may have stepped past t0); a full table restarts there.
    double tc = t0;
    CVodeGetCurrentTime(m.mem, &tc);
    const double* yv = N_VGetArrayPointer(m.y);
    for (std::size_t i = 0; i < m.n; ++i) m.trial.x[i] = Eigen::Vector3d(yv[3 * i], yv[3 * i + 1], yv[3 * i + 2]);
    if (!m.assign_slots(m.trial.x)) m.restart_from(yv, tc);
  }
  double t = 0.0;
  CVodeGetCurrentTime(m.mem, &t);
  std::fill(m.held.begin(), m.held.end(), 0);
  // An event beyond t_out (a spring reaching d_max, a full slot table) is not acted on there: the
  // solver restarts at t_out from its interpolant and finds it again (a reset or a restart at a time
  // beyond the next output would leave no interpolant for that output).
  bool restart_at_output = false;
  while (t < t_out) {
    const int flag = CVode(m.mem, t_out, m.y, &t, CV_ONE_STEP);
    CVodeGetLastStep(m.mem, &m.last_h);
    if (flag == CV_ROOT_RETURN) {  // a pair crossed bond_gap; a spring reached d_max (cap_mode reset, lose)
      if (t < t_out) m.act_on_roots(t);
      else restart_at_output = true;
    }
    if (flag < 0) {
      long nst = 0;
      CVodeGetNumSteps(m.mem, &nst);
      char* name = CVodeGetReturnFlagName(flag);
      const std::string flag_name = name ? name : "?";
      free(name);
      throw NumericalError(fmt::format(
          "integrator 'overdamped': CVODE stopped at t = {:g} s (strain {:.5g}) with flag {} ({}); last step {:g} s, "
          "{} steps since the last restart, {} overlap rejections; loosen rtol/atol_* or raise max_steps "
          "(docs/integrators.md)",
          t, t * m.clock.shear_rate, flag, flag_name, m.last_h, nst, m.overlap_rejections));
    }
    // The neighbour list must cover the state the solver reached (no particle moved more than half
    // the skin): else rebuild it there. Pairs that come close to bonding take a free slot; when none
    // is left the solver restarts from this state with a compacted table.
    const double* yv = N_VGetArrayPointer(m.y);
    for (std::size_t i = 0; i < m.n; ++i) m.trial.x[i] = Eigen::Vector3d(yv[3 * i], yv[3 * i + 1], yv[3 * i + 2]);
    if (!sys.neighbors().covers(m.trial)) {
      ContactHistory scratch = sys.history();
      sys.neighbors().update(m.trial, scratch, true);
      ++m.inner_rebuilds;
    }
    if (!m.assign_slots(m.trial.x)) {
      if (t < t_out) m.restart_from(yv, t);
      else restart_at_output = true;
    }
  }
  // The state at the end of the output step (CVODE's interpolant), its velocities and history.
  m.check(CVodeGetDky(m.mem, t_out, 0, m.yout), "CVodeGetDky");
  const double* yv = N_VGetArrayPointer(m.yout);
  if (!m.unpack(yv))
    throw NumericalError(fmt::format("integrator 'overdamped': two particles overlap at t = {:g} s", t_out));
  m.velocities(t_out);
  ParticleState& s = sys.state();
  for (std::size_t i = 0; i < m.n; ++i) {
    s.x[i] = m.trial.x[i];
    if (m.inertial) {
      s.v[i] = m.velocity_in(yv, i), s.omega[i] = m.spin_in(yv, i);
    } else {
      s.v[i] = m.motion.v[i], s.omega[i] = m.motion.omega[i];
    }
  }
  // Committed history: bonded pairs keep their (capped) springs, separated ones none (as explicit).
  ContactHistory committed = m.h;
  if (m.spring) {
    const auto& pairs = sys.neighbors().pairs();
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const auto i = pairs[k].i, j = pairs[k].j;
      double* row = committed.row(k) + m.off;
      if ((s.x[j] - s.x[i]).norm() - s.radius[i] - s.radius[j] >= m.st.bond_gap) {
        for (std::size_t q = 0; q < spring::kWidth; ++q) row[q] = 0.0;
        // cap_mode lose: a pair that separated may form springs again when it comes back (the flag
        // is cleared at the output steps, as the explicit scheme clears it at its steps)
        if (m.pair_slot[k] != Impl::kNoSlot) m.lost[m.pair_slot[k]] = 0;
      }
    }
  }
  if (restart_at_output) m.restart_from(yv, t_out);
  sys.commit_with_history(dt, committed);
  return dt;
}

double Overdamped::default_dt(const Scene& s) const {
  return s.physics.shear_rate > 0.0 ? output_step_strain_ / s.physics.shear_rate : 0.0;
}

double Overdamped::max_stable_dt(const StabilityInput&, std::string& why) const {
  why = "implicit (BDF) with error control: no stability bound; run.dt_s is the output step, the internal steps adapt";
  return std::numeric_limits<double>::infinity();
}

void Overdamped::save(const StateArchive::Scope&) const { impl_->need_init = true; }
void Overdamped::restore(const StateArchive::Scope&) { impl_->need_init = true; }

void Overdamped::summary(nlohmann::json& j) const {
  const Impl& m = *impl_;
  Impl::Stats t = m.done;
  if (m.mem) t.add(m.mem);
  j["overdamped"] = {{"internal_steps", t.nst},
                     {"rhs_evaluations", t.nfe},
                     {"newton_iterations", t.nni},
                     {"newton_failures", t.ncfn},
                     {"error_test_failures", t.netf},
                     {"krylov_iterations", t.nli},
                     {"preconditioner_setups", t.npe},
                     {"solver_restarts", m.restarts},
                     {"neighbour_rebuilds_within_steps", m.inner_rebuilds},
                     {"overlap_rejections", m.overlap_rejections},
                     {"spring_resets", m.spring_resets},
                     {"springs_lost", m.springs_lost},
                     {"bond_separation_events", m.separations},
                     {"bond_formation_events", m.formations},
                     {"bond_roots_held", m.holds},
                     {"preconditioner_pattern_analyses", m.pattern_analyses},
                     {"preconditioner_refusals", m.lu_refusals},
                     {"spring_slots", m.cap},
                     {"last_internal_step_s", m.last_h}};
  if (m.spring) j["overdamped"]["slip_time_s"] = m.tau_slip;  // the cap's relaxation time in use
}

}  // namespace aggflow::modules
