// The overdamped integrator's driver (docs/integrators.md, "overdamped"): the right-hand side (the
// flow's mobility, with `inertia` the relaxation to it, and the rates of every law's history), the
// restarts and events, and the output steps. The history's slots are history_slots.hpp's, the
// preconditioner overdamped_preconditioner.hpp's, the set-up overdamped_setup.cpp's; no law and no
// flow is known here.
#include "modules/integrators/overdamped_impl.hpp"

#include "aggflow/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <map>

namespace aggflow::modules {

/// A new table and solver from positions x (velocities v, spins w), the slots from `load`.
void Overdamped::Impl::restart(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& v,
                               const std::vector<Eigen::Vector3d>& w, const HistoryState::Loader& load, double t0) {
  hist.compact(pairs(), x, trial.radius);
  std::vector<double> yv(size(), 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      yv[3 * i + a] = x[i][a];
      if (inertial) yv[3 * (n + i) + a] = v[i][a], yv[3 * (2 * n + i) + a] = w[i][a];
    }
  hist.fill(pairs(), x, trial.radius, yv.data(), load);
  rebuilds_seen = sys->neighbors().rebuilds();
  start(yv, t0);
}

/// Restart from the solver's own state at its current step (a table was full).
void Overdamped::Impl::restart_from(const double* yv, double t0) {
  std::vector<Eigen::Vector3d> x(n), v(n), w(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = Eigen::Vector3d(yv[3 * i], yv[3 * i + 1], yv[3 * i + 2]);
    if (inertial) v[i] = velocity_in(yv, i), w[i] = spin_in(yv, i);
  }
  restart(x, v, w, hist.from_state(yv), t0);
}

/// Restart from the System's committed state (first step, after a checkpoint).
void Overdamped::Impl::restart_from_system(double t0) {
  const auto& laws = hist.laws();
  const HistoryState::Loader load = [&](std::size_t l, std::size_t k, double* slot, std::uint8_t& mode) {
    return laws[l].form->load(sys->history().row(k), slot, mode);
  };
  restart(sys->state().x, sys->state().v, sys->state().omega, load, t0);
}

/// Slots for the pairs of the neighbour list at the solver's positions yv.
bool Overdamped::Impl::assign_slots(const double* yv) {
  for (std::size_t i = 0; i < n; ++i) trial.x[i] = Eigen::Vector3d(yv[3 * i], yv[3 * i + 1], yv[3 * i + 2]);
  rebuilds_seen = sys->neighbors().rebuilds();
  return hist.assign(pairs(), trial.x, trial.radius);
}

/// Positions and the history rows of the force evaluation from y. False when two solid spheres
/// overlap (no pair law is valid there).
bool Overdamped::Impl::unpack(const double* yv) {
  if (overlapping(yv)) return false;
  h.resize_rows(pairs().size());
  hist.unpack(trial, pairs(), yv, h);
  return true;
}

/// The trial positions from y; true when two solid spheres of a listed pair overlap.
bool Overdamped::Impl::overlapping(const double* yv) {
  for (std::size_t i = 0; i < n; ++i) trial.x[i] = Eigen::Vector3d(yv[3 * i], yv[3 * i + 1], yv[3 * i + 2]);
  for (const Pair& p : pairs())
    if (!((trial.x[p.j] - trial.x[p.i]).norm() > trial.radius[p.i] + trial.radius[p.j])) return true;
  return false;
}

/// Undoes an accepted step whose state has two spheres inside each other. The Newton iteration
/// can converge across a contact (the right-hand side is not evaluated at the corrected state, and
/// a law's overlap guard holds its force constant below a least gap), and no pair law holds there:
/// the next right-hand side, or a restart at an event in that step, would fail without recovery
/// (CV_FIRST_RHSFUNC_ERR). The solver restarts from the step's start (CVODE's interpolant there
/// is the accepted state of the step before) with a tenth of the step. t: set to that start.
bool Overdamped::Impl::roll_back_overlap(double& t) {
  if (!overlapping(N_VGetArrayPointer(y))) {
    rollbacks_in_a_row = 0;
    return false;
  }
  double tn = 0.0, hu = 0.0;
  check(CVodeGetCurrentTime(mem, &tn), "CVodeGetCurrentTime");
  check(CVodeGetLastStep(mem, &hu), "CVodeGetLastStep");
  const double tb = tn - hu;
  check(CVodeGetDky(mem, tb, 0, y), "CVodeGetDky");
  if (overlapping(N_VGetArrayPointer(y)) || ++rollbacks_in_a_row > kMaxRollbacksInARow)
    throw NumericalError(fmt::format(
        "integrator 'overdamped': two particles overlap at the step to t = {:g} s (strain {:.5g}) and could not be "
        "kept apart by retrying the step smaller ({} times); tighten rtol/atol_* (docs/integrators.md)",
        tn, tn * clock.shear_rate, rollbacks_in_a_row));
  ++overlap_rollbacks;
  done.add(mem);  // CVodeReInit zeroes the counters
  check(CVodeSetInitStep(mem, 0.1 * hu), "CVodeSetInitStep");
  check(CVodeReInit(mem, tb, y), "CVodeReInit");
  t = tb;
  return true;
}

/// Velocities at the unpacked trial state (forces, then the flow's mobility).
void Overdamped::Impl::velocities(double t) {
  clock.time = t;
  sys->evaluate_with_history(trial, h, acc, clock, false);
  sys->flow().mobility(trial, acc.gamma, acc.gamma_rot, motion);
}

int Overdamped::Impl::rhs(double t, const double* yv, double* yd) {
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
  // the laws' rates follow the particles' velocities: the state's with inertia, else the mobility's
  hist.rates({trial, inertial ? vel : motion.v, inertial ? spn : motion.omega}, pairs(), yv, yd);
  return 0;
}

int Overdamped::Impl::precondition_setup(double t, const double* yv, int* jcur, double gamma) {
  if (!unpack(yv)) return 1;
  clock.time = t;
  *jcur = 1;
  if (finite_differences) {
    velocities(t);
    if (inertial)
      for (std::size_t i = 0; i < n; ++i) vel[i] = velocity_in(yv, i), spn[i] = spin_in(yv, i);
  }
  const std::vector<Eigen::Vector3d>* v = finite_differences ? (inertial ? &vel : &motion.v) : nullptr;
  const std::vector<Eigen::Vector3d>* w = finite_differences ? (inertial ? &spn : &motion.omega) : nullptr;
  return pre->setup(*sys, h, clock, yv, gamma, v, w) ? 0 : 1;
}

void Overdamped::Impl::act_on_roots(double t) {
  check(CVodeGetRootInfo(mem, roots_found.data()), "CVodeGetRootInfo");
  long steps_now = 0;
  CVodeGetNumSteps(mem, &steps_now);
  hist.act_on_roots(pairs(), roots_found.data(), N_VGetArrayPointer(y), steps_now + done.nst);
  done.add(mem);  // CVodeReInit zeroes the counters
  // The rest of the state is smooth: start again from a tenth of the last step, not from CVODE's
  // own estimate (which begins orders of magnitude smaller and costs tens of steps to grow).
  if (last_h > 0.0) check(CVodeSetInitStep(mem, 0.1 * last_h), "CVodeSetInitStep");
  check(CVodeReInit(mem, t, y), "CVodeReInit");
}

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
  d.integer("max_order", 0,
            "largest BDF order (1-5); 0: 5, or 2 with inertia or with a mobility that couples the particles (rpy), "
            "whose modes near the imaginary axis BDF 3-5 does not damp")
      .min(0).max(5);
  d.integer("max_newton_iterations", 3, "most Newton iterations of one step before it is retried smaller").min(1).max(50);
  d.integer("setup_interval_steps", 1,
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
  if (const auto* it = p.item("inertia")) m.inertia_mark = it->mark;
  if (m.inertia_mark.file.empty()) m.inertia_mark.file = p.block.empty() ? "integrator" : p.block;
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
    if (!m.assign_slots(yv)) m.restart_from(yv, tc);
  }
  double t = 0.0;
  CVodeGetCurrentTime(m.mem, &t);
  m.hist.release_holds();
  // An event beyond t_out (a law's event, a full slot table) is not acted on there: the solver
  // restarts at t_out from its interpolant and finds it again (a reset or a restart at a time
  // beyond the next output would leave no interpolant for that output).
  bool restart_at_output = false;
  while (t < t_out) {
    const int flag = CVode(m.mem, t_out, m.y, &t, CV_ONE_STEP);
    CVodeGetLastStep(m.mem, &m.last_h);
    if (flag >= 0 && m.roll_back_overlap(t)) continue;  // the step's events are found again
    if (flag == CV_ROOT_RETURN) {  // a pair crossed an existence gap; a law's event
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
    // the skin): else rebuild it there. Pairs that come close to forming history take a free slot;
    // when none is left the solver restarts from this state with a compacted table.
    const double* yv = N_VGetArrayPointer(m.y);
    for (std::size_t i = 0; i < m.n; ++i) m.trial.x[i] = Eigen::Vector3d(yv[3 * i], yv[3 * i + 1], yv[3 * i + 2]);
    if (!sys.neighbors().covers(m.trial)) {
      ContactHistory scratch = sys.history();
      sys.neighbors().update(m.trial, scratch, true);
      ++m.inner_rebuilds;
    }
    if (!m.assign_slots(yv)) {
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
  // Committed history: pairs within a law's gap keep theirs, the others none (as explicit).
  ContactHistory committed = m.h;
  m.hist.commit(s, sys.neighbors().pairs(), committed);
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

// The counters go with the checkpoint, so that a resumed run's summary counts the whole run as the
// uninterrupted one's does (the live solver's are in: both runs restart the solver here).
void Overdamped::save(const StateArchive::Scope& a) const {
  const Impl& m = *impl_;
  Impl::Stats t = m.done;
  if (m.mem) t.add(m.mem);
  a.put("counters", std::vector<std::int64_t>{t.nst, t.nfe, t.nni, t.ncfn, t.netf, t.nli, t.npe, m.restarts,
                                              m.overlap_rejections, m.inner_rebuilds, m.hist.separations,
                                              m.hist.formations, m.hist.holds, m.pre ? m.pre->pattern_analyses : 0,
                                              m.pre ? m.pre->refusals : 0, m.overlap_rollbacks});
  impl_->need_init = true;
}
void Overdamped::restore(const StateArchive::Scope& a) {
  Impl& m = *impl_;
  m.free_solver();  // a live solver's counters are in the restored ones
  const auto& c = a.ints("counters");
  if (c.size() != 15 && c.size() != 16)
    throw IoError(fmt::format("integrator 'overdamped': the checkpoint's counters have {} entries, not 16", c.size()));
  m.done = {c[0], c[1], c[2], c[3], c[4], c[5], c[6]};
  m.restarts = c[7], m.overlap_rejections = c[8], m.inner_rebuilds = c[9];
  m.hist.separations = c[10], m.hist.formations = c[11], m.hist.holds = c[12];
  m.restored_pre_counts = {c[13], c[14]};
  if (m.pre) m.pre->pattern_analyses = c[13], m.pre->refusals = c[14];
  m.overlap_rollbacks = c.size() > 15 ? c[15] : 0;  // 15 counters: a checkpoint without this count
  m.need_init = true;
}

void Overdamped::summary(nlohmann::json& j) const {
  const Impl& m = *impl_;
  Impl::Stats t = m.done;
  if (m.mem) t.add(m.mem);
  auto& o = j["overdamped"];
  o = {{"internal_steps", t.nst},
       {"rhs_evaluations", t.nfe},
       {"newton_iterations", t.nni},
       {"newton_failures", t.ncfn},
       {"error_test_failures", t.netf},
       {"krylov_iterations", t.nli},
       {"preconditioner_setups", t.npe},
       {"max_order", m.order},
       {"solver_restarts", m.restarts},
       {"neighbour_rebuilds_within_steps", m.inner_rebuilds},
       {"overlap_rejections", m.overlap_rejections},
       {"overlap_rollbacks", m.overlap_rollbacks},
       {"bond_separation_events", m.hist.separations},
       {"bond_formation_events", m.hist.formations},
       {"bond_roots_held", m.hist.holds},
       {"preconditioner_pattern_analyses", m.pre ? m.pre->pattern_analyses : 0},
       {"preconditioner_refusals", m.pre ? m.pre->refusals : 0},
       {"spring_slots", m.hist.slots()},
       {"last_internal_step_s", m.last_h}};
  // What the state carries of each law's history, and each law's events and relaxation time under
  // its block (two laws of one kind write the same keys); a key that one law alone writes is given
  // at the top level as well.
  auto& vars = o["history_variables"] = nlohmann::json::array();
  auto& per_law = o["history_laws"] = nlohmann::json::array();
  std::map<std::string, int> writers;
  for (const auto& law : m.hist.laws()) {
    auto& v = vars.emplace_back(nlohmann::json::array());
    for (const auto& var : law.form->variables()) v.push_back(var.name + " (" + var.unit + ")");
    nlohmann::json lj = nlohmann::json::object();
    law.form->summary(lj);
    for (const auto& [k, value] : lj.items()) ++writers[k];
    lj["block"] = law.block;
    per_law.push_back(std::move(lj));
  }
  for (const auto& lj : per_law)
    for (const auto& [k, value] : lj.items())
      if (k != "block" && writers[k] == 1) o[k] = value;
}

}  // namespace aggflow::modules

