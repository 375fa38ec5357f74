#pragma once
// The state the overdamped integrator's files share (docs/integrators.md, "overdamped"): its
// settings, the CVODE solver, the problem (the particles' drag and the flow's gradient, the laws'
// history slots, the preconditioner) and the scratch of an evaluation. overdamped.cpp drives the
// steps, overdamped_setup.cpp sets up the problem and the solver.
//
// State vector y: the positions (3 per particle), with `inertia` the velocities and spins (3 each
// per particle), then every law's history slots (HistoryState). The solver restarts only when a
// law has no free slot (the table is then compacted), at a checkpoint and at the first step.

#include "modules/integrators/history_slots.hpp"
#include "modules/integrators/overdamped.hpp"
#include "modules/integrators/overdamped_preconditioner.hpp"

#include "aggflow/system.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

#include <memory>
#include <utility>
#include <vector>

namespace aggflow::modules {

struct Overdamped::Impl {
  // settings
  double rtol, atol_gap, atol_load, max_step_strain, slip_time_rel, slip_shear_rel, linear_tolerance;
  int max_order, krylov_dim, max_newton, setup_interval;
  int order = 5;  // the BDF order cap in use (max_order, or its default for this problem; first_use)
  long long max_steps;
  bool inertial = false;  // `inertia`: the second-order form (velocities and spins in the state)
  SourceMark inertia_mark;

  // solver
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr, yout = nullptr, atol = nullptr;
  SUNLinearSolver ls = nullptr;
  bool need_init = true;
  double last_h = 0.0;

  // problem
  System* sys = nullptr;
  HistoryState hist;
  std::size_t n = 0;
  std::size_t ns = 0;  // first row of the slots: 3 n, or 9 n with inertia
  std::size_t rebuilds_seen = 0;
  double gap_eq = 0.0;
  bool finite_differences = false;           // a law's blocks are finite differences (they need velocities)
  std::vector<double> drag, rot_mobility;    // per particle: zeta, 1/zeta_r (0 without rotation)
  std::vector<Eigen::Vector3d> vel, spn;     // with `inertia`: the velocities and spins of the trial state
  std::vector<Eigen::Matrix3d> flow_gradient;
  std::unique_ptr<OverdampedPreconditioner> pre;

  // scratch (the RHS is called from CVODE with the Impl as user data)
  ParticleState trial;
  ContactHistory h;
  ForceAccumulator acc;
  Motion motion;
  Clock clock;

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
  long restarts = 0, overlap_rejections = 0, inner_rebuilds = 0;
  long overlap_rollbacks = 0;  // accepted steps undone for an overlap (roll_back_overlap)
  int rollbacks_in_a_row = 0;
  static constexpr int kMaxRollbacksInARow = 20;
  std::pair<long, long> restored_pre_counts{0, 0};  // from a checkpoint: the preconditioner's counters
  std::vector<int> root_dir, roots_found;

  Impl() = default;
  ~Impl() { free_solver(); }

  std::size_t size() const { return hist.size(); }
  const std::vector<Pair>& pairs() const { return sys->neighbors().pairs(); }
  /// With `inertia`: particle i's velocity and spin in a state vector.
  Eigen::Vector3d velocity_in(const double* yv, std::size_t i) const { return Eigen::Vector3d(yv + 3 * (n + i)); }
  Eigen::Vector3d spin_in(const double* yv, std::size_t i) const { return Eigen::Vector3d(yv + 3 * (2 * n + i)); }

  void free_solver();
  void check(int flag, const char* what) const;

  /// A new table and solver from positions x (velocities v, spins w), the slots from `load`.
  void restart(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& v,
               const std::vector<Eigen::Vector3d>& w, const HistoryState::Loader& load, double t0);
  /// Restart from the solver's own state at its current step (a table was full).
  void restart_from(const double* yv, double t0);
  /// Restart from the System's committed state (first step, after a checkpoint).
  void restart_from_system(double t0);
  /// Slots for the pairs of the neighbour list at the solver's positions yv.
  bool assign_slots(const double* yv);

  // ---- evaluation ---------------------------------------------------------------------------
  /// Positions and the history rows of the force evaluation from y. False when two solid spheres
  /// overlap (no pair law is valid there).
  bool unpack(const double* yv);
  bool overlapping(const double* yv);
  bool roll_back_overlap(double& t);
  /// Velocities at the unpacked trial state (forces, then the flow's mobility).
  void velocities(double t);

  int rhs(double t, const double* yv, double* yd);

  int precondition_setup(double t, const double* yv, int* jcur, double gamma);
  /// An event (CVODE stopped at a root), after which the solver continues from the changed state:
  /// a pair's history formed or removed at its law's existence gap (its force vanishes at once at a
  /// removal, a jump of the right-hand side that BDF would step over by rejected steps:
  /// docs/integrators.md, "The cap and the bond events"), or a law's own event (a spring reaching
  /// d_max with cap_mode reset or lose).
  void act_on_roots(double t);

  // ---- set-up (overdamped_setup.cpp) ------------------------------------------------------
  /// A new solver from state y0 at t0.
  void start(std::vector<double>& y0, double t0);


  static int cv_rhs(double t, N_Vector yv, N_Vector yd, void* ud);
  static int cv_psetup(double t, N_Vector yv, N_Vector, int /*jok*/, int* jcur, double gamma, void* ud);
  static int cv_psolve(double, N_Vector, N_Vector, N_Vector r, N_Vector z, double, double, int, void* ud);
  static void cv_silent(int, const char*, const char*, char*, void*) {}
  static int cv_roots(double, N_Vector yn, double* g, void* ud);

  void first_use(System& s);
};

}  // namespace aggflow::modules
