#pragma once
// The component interfaces of the kernel (docs/design.md). The kernel knows particles, pairs, time
// and configuration; it knows no force law, flow solver or integrator by name.
//
// One virtual call per component per evaluation: every per-pair or per-particle loop lives inside
// the component, as a templated kernel over the plain arrays of ParticleState and ForceAccumulator.
// Each component declares the hooks of the step it needs (`hooks()`); the System calls only those.
//
// The step contract (docs/design.md, "The step contract"): evaluating forces at a trial state is
// pure (const: it changes nothing); state advances only in the explicit calls made once a step is
// accepted (commit, begin_step/end_step of a flow); every stateful component saves and restores
// itself (save/restore), which serves rejected steps, checkpoints and resumed runs alike.

#include "aggflow/communicator.hpp"
#include "aggflow/forces.hpp"
#include "aggflow/pairs.hpp"
#include "aggflow/params.hpp"
#include "aggflow/particles.hpp"
#include "aggflow/state_archive.hpp"

#include <nlohmann/json.hpp>
#include <spdlog/logger.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace aggflow {

/// Hooks of one time step, in the order the System calls them.
enum Hook : unsigned {
  kHookBeginStep = 1u << 0,  ///< flows: once per step before its evaluations (a sub-cycled fluid advances)
  kHookForce = 1u << 1,      ///< every evaluation: add to the force accumulator (pure)
  kHookCommit = 1u << 2,     ///< once a step is accepted (interactions: diagnostics; flows: end_step)
  kHookSample = 1u << 3,     ///< at sampling steps (observables)
  kHookWrite = 1u << 4,      ///< at output steps (outputs)
};

/// Where the run stands.
struct Clock {
  long long step = 0;
  double time = 0.0;        ///< s
  double dt = 0.0;          ///< s
  double shear_rate = 0.0;  ///< 1/s
  double strain() const { return shear_rate * time; }
};

/// Physical constants shared by several components (config blocks `particles` and `fluid`).
struct Physics {
  double particle_radius = 1e-6;      ///< Rp, m
  double particle_density = 1000.0;   ///< kg/m^3
  double hamaker = 5.92e-21;          ///< A_H, J (a material property shared by the cohesive laws)
  double fluid_viscosity = 1e-3;      ///< mu, Pa s
  double fluid_density = 1000.0;      ///< kg/m^3
  double shear_rate = 265.259;        ///< gamma-dot of u = gamma-dot z e_x, 1/s
  double particle_mass() const;       ///< rho_p 4/3 pi Rp^3
};

class InteractionModel;
class Integrator;

/// What every component may ask of the scene it is part of. Built by the kernel before the
/// components; the interactions are attached once they exist.
class Scene {
 public:
  Physics physics;
  std::shared_ptr<spdlog::logger> log;
  unsigned long long seed = 1;
  int threads = 1;
  std::filesystem::path out_dir;
  /// The run's MPI ranks (one, serial, unless started by mpirun): a flow may split its lattice over
  /// them; everything else is replicated on every rank, and only rank 0 writes the run's files.
  const Communicator* comm = &serial_communicator();
  std::filesystem::path config_dir;  ///< directory of the config file: relative paths in it resolve here
  std::vector<InteractionModel*> interactions;
  const Integrator* integrator = nullptr;  ///< attached once built (a flow may ask it how particles move)
  double dt = 0.0;        ///< DEM time step, s
  double end_time = 0.0;  ///< planned end of the run, s
  /// The run block, with the run-level keys that modules declare (Registries::run_keys); null for a
  /// component built outside a run.
  const Params* run = nullptr;

  /// Sum of the normal forces of every interaction at centre distance r (positive: repulsive), N.
  double normal_force(double r, double ri, double rj) const;
  /// The equilibrium centre distance of the combined cohesive potential: the outermost zero
  /// crossing of the normal force from repulsive to attractive. Throws when there is none.
  double contact_distance(double ri, double rj) const;
  /// The same, or nothing when the laws have no cohesive well (a purely repulsive contact).
  std::optional<double> find_contact_distance(double ri, double rj) const;
  /// Largest attractive normal force beyond contact_distance ((Fn)max, docs/interactions.md), N;
  /// 0 without a cohesive well.
  double max_attraction(double ri, double rj) const;
  /// Largest surface gap at which any interaction acts, m.
  double cutoff_gap(double ri, double rj) const;
  /// Steps between events given as a strain interval (samples, frames): round(strain / (shear_rate
  /// dt)), at least 1. Without shear strain does not advance: 100 events over the run instead.
  long long strain_interval_steps(double interval_strain) const;

  /// Notes to show in the log and record in summary.json ("skipped": what this scene does not need).
  std::vector<std::string> notes;
};

/// What happened to a pair during an evaluation (an integrator that handles events asks for them).
struct PairEvent {
  enum Kind : std::uint8_t { BondFormed, BondBroken, SpringCapped };
  Kind kind;
  std::uint32_t i, j;
};

/// Diagnostic counts of one evaluation of one model (pairs under the overlap guard, bonded pairs,
/// capped springs, ...); the System hands those of the accepted evaluation to commit().
struct Tally {
  std::size_t count[4] = {0, 0, 0, 0};
};

/// The pairs of an evaluation and their contact history.
struct PairView {
  const std::vector<Pair>& pairs;
  const ContactHistory& history;        ///< at the start of the step (the committed history)
  ContactHistory* next = nullptr;       ///< explicit step: write the history this step leaves (advanced
                                        ///< over Clock::dt with the trial velocities); nullptr: forces
                                        ///< of `history` as given (an integrator carrying it as state)
  Tally* tally = nullptr;               ///< this model's diagnostics (may be null)
  std::vector<PairEvent>* events = nullptr;  ///< events of this evaluation, when asked for
};

/// 3x3 blocks of a derivative dF/dx (block row: force on particle `row`, column: position of `col`);
/// blocks with the same (row, col) add.
struct JacobianBlocks {
  struct Block {
    std::uint32_t row, col;
    Eigen::Matrix3d m;
  };
  std::vector<Block> blocks;
};

class InteractionModel {
 public:
  virtual ~InteractionModel() = default;
  virtual unsigned hooks() const { return kHookForce; }
  /// Largest surface gap (r - ri - rj) at which the model acts, m.
  virtual double cutoff_gap(double ri, double rj) const = 0;
  /// Normal force on j along n_ij = (x_j - x_i)/r, positive when repulsive, at centre distance r.
  /// Used for analysis only (equilibrium gap, force barrier, stiffness), never per step.
  virtual double normal_force(double /*r*/, double /*ri*/, double /*rj*/) const { return 0.0; }
  /// Tangential stiffness of the pair, N/m (for the integrators' stability bounds).
  virtual double tangential_stiffness() const { return 0.0; }
  /// Doubles of contact history per pair that this model needs (0: none, nothing is allocated).
  virtual std::size_t history_width() const { return 0; }
  /// Called once with the offset of this model's history columns.
  virtual void bind_history(std::size_t /*offset*/) {}
  virtual void setup(const Scene&, const ParticleState&) {}
  /// Add the contribution of every pair at the trial state `s` to the accumulator (one call per
  /// evaluation). Pure: reads the state and the history it is given, writes only acc and the
  /// outputs of `pairs` (next, tally, events).
  virtual void add_forces(const ParticleState& s, const PairView& pairs, ForceAccumulator& acc, const Clock& c) const = 0;
  /// Analytic dF/dx of this model's pair forces at `s` (history as given), added to `out`. Returns
  /// false when the model has none (the System then uses coloured finite differences).
  virtual bool add_position_jacobian(const ParticleState&, const PairView&, JacobianBlocks&) const { return false; }
  /// A step was accepted: `tally` is what its evaluation counted (kHookCommit).
  virtual void commit(const ParticleState&, const PairView& /*committed*/, const Tally& /*tally*/, const Clock&) {}
  /// State that is not contact history (the kernel saves that): diagnostics that the summary reports.
  virtual void save(const StateArchive::Scope&) const {}
  virtual void restore(const StateArchive::Scope&) {}
  virtual void summary(nlohmann::json&) const {}
};

/// Velocities of the particles from the non-hydrodynamic forces and torques on them, for flows that
/// are a mobility (free draining: one Stokes sphere each; a mobility matrix couples them all).
struct Motion {
  std::vector<Eigen::Vector3d> v, omega;
};

class FlowModel {
 public:
  virtual ~FlowModel() = default;
  virtual unsigned hooks() const { return kHookForce; }
  virtual void setup(const Scene&, const ParticleState&) {}
  /// Once per step, before its evaluations, from the accepted state at the step's start
  /// (kHookBeginStep): a resolved fluid exchanges momentum with the particles and advances over the
  /// step (or its sub-cycle). Explicit, like commit: not part of an evaluation.
  virtual void begin_step(const ParticleState&, const Clock&) {}
  /// Hydrodynamic force and torque at the trial state in the linear form (kHookForce). Pure.
  virtual void add_forces(const ParticleState& s, ForceAccumulator& acc, const Clock& c) const = 0;
  /// The step was accepted; `s` is the state at its end (kHookCommit).
  virtual void end_step(const ParticleState&, const Clock&) {}
  /// True when the flow gives velocities from forces (mobility()); integrators without inertia need it.
  virtual bool has_mobility() const { return false; }
  /// Velocities at state `s` under the non-hydrodynamic forces F and torques T on the particles:
  /// v = u(x) + M F (and the rotational blocks). Pure. Only when has_mobility().
  virtual void mobility(const ParticleState& /*s*/, const std::vector<Eigen::Vector3d>& /*F*/,
                        const std::vector<Eigen::Vector3d>& /*T*/, Motion& /*out*/) const {}
  /// The undisturbed flow at x, m/s (u = gamma-dot z e_x for the study).
  virtual Eigen::Vector3d undisturbed_velocity(const Eigen::Vector3d& x) const = 0;
  /// Magnitude of the translational drag coefficient of a sphere of radius r, kg/s (0: no drag);
  /// the integrators use it for their stability bounds.
  virtual double drag_coefficient(double /*r*/) const { return 0.0; }
  /// Magnitude of the rotational drag coefficient, kg m^2/s (0: none).
  virtual double rotational_drag_coefficient(double /*r*/) const { return 0.0; }
  virtual void save(const StateArchive::Scope&) const {}
  virtual void restore(const StateArchive::Scope&) {}
  /// Files the flow writes (fields), relative to the output directory: a checkpoint keeps them as
  /// they were, so that a resumed run continues them without a gap.
  virtual std::vector<std::string> files() const { return {}; }
  /// Create the files (or, on `resume`, reopen them for appending: the kernel put them back as they
  /// were at the checkpoint). Called once the run's outputs are opened, never by validate.
  virtual void open_files(bool /*resume*/) {}
  virtual void summary(nlohmann::json&) const {}
  /// Flush and close (also after an error).
  virtual void finish() {}
};

/// Inputs of an integrator's stability bound.
struct StabilityInput {
  double mass = 0.0;           ///< kg
  double inertia = 0.0;        ///< kg m^2
  double drag = 0.0;           ///< translational drag coefficient |beta|, kg/s
  double rotational_drag = 0.0;  ///< rotational drag coefficient |beta_rot|, kg m^2/s
  double normal_stiffness = 0.0;      ///< largest normal pair stiffness seen in the well, N/m
  double tangential_stiffness = 0.0;  ///< N/m
  int max_neighbors = 12;      ///< bonds per particle that may act in series
};

class System;

class Integrator {
 public:
  virtual ~Integrator() = default;
  /// Take one step from the System's accepted state: evaluate forces (as often as the method needs,
  /// at any trial state), then commit the accepted state (System::commit). Returns the step taken, s.
  virtual double advance(System& sys) = 0;
  /// True when every step has the configured dt (the loop then counts steps; else it follows time).
  virtual bool fixed_step() const { return true; }
  /// True when the velocities come from the flow's mobility (no per-particle drag form needed).
  virtual bool uses_mobility() const { return false; }
  /// run.dt_s when the config does not give it, s (0: the kernel's default). An integrator whose
  /// steps adapt inside advance() takes run.dt_s as its output step.
  virtual double default_dt(const Scene&) const { return 0.0; }
  /// The largest stable step for these inputs, s, and a one-line statement of the bound.
  virtual double max_stable_dt(const StabilityInput& in, std::string& why) const = 0;
  /// True when writing a checkpoint changes the run that follows it (the integrator restarts
  /// there, as an implicit solver whose history the checkpoint cannot hold). The loop then writes
  /// checkpoints on their schedule only: an interruption keeps the last scheduled one, so that the
  /// resumed run is bitwise the uninterrupted one (docs/checkpoint.md).
  virtual bool checkpoint_changes_run() const { return false; }
  virtual void save(const StateArchive::Scope&) const {}
  virtual void restore(const StateArchive::Scope&) {}
  virtual void summary(nlohmann::json&) const {}
};

/// Everything a generator may use to build the initial configuration.
class Generator {
 public:
  virtual ~Generator() = default;
  virtual ParticleState generate(const Scene& scene) = 0;
  virtual void summary(nlohmann::json&) const {}
};

class Observable {
 public:
  virtual ~Observable() = default;
  virtual unsigned hooks() const { return kHookSample; }
  virtual void setup(const Scene&, const ParticleState&, const Clock&) {}
  /// Take one sample (the loop calls this at every sampling step, including step 0).
  virtual void sample(const ParticleState& s, const Clock& c) = 0;
  /// Columns this observable adds to timeseries.csv, and the values of the latest sample.
  virtual std::vector<std::string> columns() const { return {}; }
  virtual void values(std::vector<double>& row) const { (void)row; }
  /// Ask the loop to stop (e.g. after breakage when the config says so): the run ends as stopped,
  /// with stop_reason() as summary.json's message.
  virtual bool stop_requested() const { return false; }
  virtual std::string stop_reason() const { return {}; }
  /// The run reached what it was run for (a steady state under run.until_steady): it ends as
  /// completed, with this as the reason. Empty: not reached.
  virtual std::string goal_reached() const { return {}; }
  /// Running values (averages, histories) that a resumed run needs.
  virtual void save(const StateArchive::Scope&) const {}
  virtual void restore(const StateArchive::Scope&) {}
  virtual void summary(nlohmann::json&) const {}
};

class Output {
 public:
  virtual ~Output() = default;
  virtual unsigned hooks() const { return kHookWrite; }
  /// Create the output files. `resume`: they exist as they were at the checkpoint (the kernel put
  /// them back); open them for appending instead.
  virtual void open(const Scene&, const ParticleState&, const nlohmann::json& resolved_config, bool resume) = 0;
  /// Steps between writes (the loop calls write() when step % interval == 0 and at the end).
  virtual long long interval() const = 0;
  virtual void write(const ParticleState& s, const Clock& c, const PairView& pairs) = 0;
  /// Files written, relative to the output directory (kept in a checkpoint as they were).
  virtual std::vector<std::string> files() const = 0;
  /// Make the files complete on disk now (before a checkpoint copies them).
  virtual void flush() {}
  virtual void save(const StateArchive::Scope&) const {}
  virtual void restore(const StateArchive::Scope&) {}
  /// Flush and close; must leave a readable file also after an error.
  virtual void finish() {}
  virtual void summary(nlohmann::json&) const {}
};

}  // namespace aggflow
