// The overdamped integrator's set-up (docs/integrators.md, "overdamped"): what it asks of the flow
// (a mobility; with `inertia` the capability drag_relaxation) and of the particles, the laws'
// history with their scales, and a CVODE solver with its tolerances, limits, preconditioner and root
// functions.
#include "modules/integrators/overdamped_impl.hpp"
#include "modules/integrators/serial_vector.hpp"

#include "aggflow/error.hpp"
#include "aggflow/flow_capabilities.hpp"

#include <cvode/cvode_ls.h>
#include <sunlinsol/sunlinsol_spgmr.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

namespace aggflow::modules {

void Overdamped::Impl::free_solver() {
  if (mem) done.add(mem), CVodeFree(&mem);
  if (ls) SUNLinSolFree(ls);
  if (y) N_VDestroy(y);
  if (yout) N_VDestroy(yout);
  if (atol) N_VDestroy(atol);
  mem = nullptr, ls = nullptr, y = yout = atol = nullptr;
  if (ctx) SUNContext_Free(&ctx);
  ctx = nullptr;
}

void Overdamped::Impl::check(int flag, const char* what) const {
  if (flag < 0) throw NumericalError(fmt::format("integrator 'overdamped': {} failed (SUNDIALS flag {})", what, flag));
}

/// A new solver from state y0 at t0.
void Overdamped::Impl::start(std::vector<double>& y0, double t0) {
  free_solver();
  ++restarts;
  hist.on_start(pairs(), y0.data());
  check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  const std::size_t m = size();
  y = new_serial_vector(static_cast<sunindextype>(m), ctx);  // optimised operations
  yout = N_VClone(y);
  atol = N_VClone(y);
  double* yv = N_VGetArrayPointer(y);
  double* av = N_VGetArrayPointer(atol);
  std::copy(y0.begin(), y0.end(), yv);
  // Absolute tolerances in the units that matter: the equilibrium gap for positions, each law's
  // tolerance scale for its slots (a tolerance relative to absolute positions would allow errors
  // of the size of the gap far from the origin).
  for (std::size_t q = 0; q < ns; ++q) av[q] = atol_gap * gap_eq;
  for (const auto& law : hist.laws())
    for (std::size_t q = 0; q < law.width * law.cap; ++q) av[law.y0 + q] = atol_load * law.form->tolerance_scale(q % law.width);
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
  check(CVodeSetMaxOrd(mem, order), "CVodeSetMaxOrd");
  check(CVodeSetMaxNumSteps(mem, max_steps), "CVodeSetMaxNumSteps");
  check(CVodeSetMaxErrTestFails(mem, 20), "CVodeSetMaxErrTestFails");
  check(CVodeSetMaxConvFails(mem, 50), "CVodeSetMaxConvFails");
  check(CVodeSetMaxNonlinIters(mem, max_newton), "CVodeSetMaxNonlinIters");
  if (const double g = clock.shear_rate; g > 0.0 && max_step_strain > 0.0)
    check(CVodeSetMaxStep(mem, max_step_strain / g), "CVodeSetMaxStep");
  CVodeSetErrHandlerFn(mem, &Impl::cv_silent, nullptr);  // failures become NumericalError below
  ls = SUNLinSol_SPGMR(y, SUN_PREC_RIGHT, krylov_dim, ctx);
  if (!ls) throw NumericalError("integrator 'overdamped': SUNLinSol_SPGMR failed");
  // The contacts' stiffness changes steeply with the gap: set-ups every setup_interval steps (by
  // default every step), more often than CVODE's 20 (docs/integrators.md, "Solver").
  check(CVodeSetLSetupFrequency(mem, setup_interval), "CVodeSetLSetupFrequency");
  check(CVodeSetLinearSolver(mem, ls, nullptr), "CVodeSetLinearSolver");
  check(CVodeSetPreconditioner(mem, &Impl::cv_psetup, &Impl::cv_psolve), "CVodeSetPreconditioner");
  // GMRES stops at linear_tolerance times the Newton iteration's own tolerance (CVODE's epslin,
  // 0.05 by default there). The preconditioner is nearly the Newton matrix, so one Krylov
  // iteration mostly suffices and a tighter solve buys no faster Newton convergence
  // (docs/integrators.md, "Solver").
  check(CVodeSetEpsLin(mem, linear_tolerance), "CVodeSetEpsLin");
  if (hist.roots() > 0) {
    check(CVodeRootInit(mem, static_cast<int>(hist.roots()), &Impl::cv_roots), "CVodeRootInit");
    hist.root_directions(root_dir);
    check(CVodeSetRootDirection(mem, root_dir.data()), "CVodeSetRootDirection");
    check(CVodeSetNoInactiveRootWarn(mem), "CVodeSetNoInactiveRootWarn");
    roots_found.assign(hist.roots(), 0);
  }
  need_init = false;
}

int Overdamped::Impl::cv_rhs(double t, N_Vector yv, N_Vector yd, void* ud) {
  return static_cast<Impl*>(ud)->rhs(t, N_VGetArrayPointer(yv), N_VGetArrayPointer(yd));
}

int Overdamped::Impl::cv_psetup(double t, N_Vector yv, N_Vector, int /*jok*/, int* jcur, double gamma, void* ud) {
  return static_cast<Impl*>(ud)->precondition_setup(t, N_VGetArrayPointer(yv), jcur, gamma);
}

int Overdamped::Impl::cv_psolve(double, N_Vector, N_Vector, N_Vector r, N_Vector z, double, double, int, void* ud) {
  return static_cast<Impl*>(ud)->pre->solve(N_VGetArrayPointer(r), N_VGetArrayPointer(z)) ? 0 : 1;
}

int Overdamped::Impl::cv_roots(double, N_Vector yn, double* g, void* ud) {
  Impl& m = *static_cast<Impl*>(ud);
  m.hist.root_functions(m.pairs(), N_VGetArrayPointer(yn), m.trial.radius, g);
  return 0;
}

void Overdamped::Impl::first_use(System& s) {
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
  const bool own_drag = dynamic_cast<const DragRelaxation*>(&flow) != nullptr;  // each particle's mobility its own
  if (inertial && !own_drag)
    throw ConfigError(inertia_mark.str(),
                      fmt::format("integrator 'overdamped' with inertia: true needs a flow with the capability '{}' "
                                  "(its mobility is each particle's own drag, as free_draining's; with rpy the "
                                  "relaxation to the mobility's velocities is not the fluid's); set inertia: false",
                                  DragRelaxation::kName));
  // The order cap. With inertia a contact is a lightly damped oscillator (stiffness k against the
  // Stokes drag: zeta^2 << 4 m k); with a mobility that couples the particles the Jacobian M dF/dx
  // is not similar to a symmetric one. Both have eigenvalues near the imaginary axis, where BDF of
  // order 3-5 is not stable and holds the step at their time scale; order 2 is A-stable and damps
  // them (docs/integrators.md, "BDF order").
  const bool oscillatory = inertial || !own_drag;
  order = max_order > 0 ? max_order : (oscillatory ? 2 : 5);
  if (oscillatory && order > 2)
    spdlog::warn("integrator 'overdamped': max_order {} with {}: BDF above order 2 is not stable for its modes near the "
                 "imaginary axis and may hold the step at their time scale (docs/integrators.md, \"BDF order\")",
                 order, inertial ? "inertia" : "a mobility that couples the particles");
  ns = (inertial ? 9 : 3) * n;
  vel.assign(n, Eigen::Vector3d::Zero()), spn.assign(n, Eigen::Vector3d::Zero());
  if (inertial)
    for (std::size_t i = 0; i < n; ++i)
      if (!(trial.mass[i] > 0.0) || !(trial.inertia[i] > 0.0))
        throw ConfigError("integrator", "integrator 'overdamped' with inertia: true needs particles with mass "
                                        "(particles.density_kg_m3 > 0)");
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
  // Every law with history (the kernel refused those without a continuous form), with the scales
  // of its relaxation and tolerances.
  const double g = s.clock().shear_rate;
  // The scales are the primary particle's (the scene's radius), so that they exist without particles.
  const HistoryScales scales{rp, flow.drag_coefficient(rp), g, slip_time_rel, slip_shear_rel};
  hist.bind(s.scene().interactions, scales, ns, g * rp);
  finite_differences = false;
  for (const auto& law : hist.laws()) finite_differences |= law.finite_differences;
  pre = std::make_unique<OverdampedPreconditioner>(
      OverdampedPreconditioner::Problem{trial, drag, rot_mobility, flow_gradient, hist, inertial});
  pre->pattern_analyses = restored_pre_counts.first, pre->refusals = restored_pre_counts.second;
}

}  // namespace aggflow::modules
