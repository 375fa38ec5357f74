#pragma once
// The component interfaces of the kernel (design.md). The kernel knows particles, pairs, time and
// configuration; it knows no force law, flow solver or integrator by name.
//
// One virtual call per component per step: every per-pair or per-particle loop lives inside the
// component, as a templated kernel over the plain arrays of ParticleState and ForceAccumulator.
// Each component declares the hooks of the step it needs (`hooks()`); the loop calls only those.

#include "aggflow/forces.hpp"
#include "aggflow/pairs.hpp"
#include "aggflow/params.hpp"
#include "aggflow/particles.hpp"

#include <nlohmann/json.hpp>
#include <spdlog/logger.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace aggflow {

/// Hooks of one time step, in the order the loop calls them.
enum Hook : unsigned {
  kHookSetup = 1u << 0,          ///< once, after the initial state exists
  kHookForce = 1u << 1,          ///< every step: add to the force accumulator
  kHookPostIntegrate = 1u << 2,  ///< every step, after positions were advanced
  kHookSample = 1u << 3,         ///< at sampling steps (observables)
  kHookWrite = 1u << 4,          ///< at output steps (outputs)
  kHookFinish = 1u << 5,         ///< once at the end (also after an error): flush, close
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

/// What every component may ask of the scene it is part of. Built by the kernel before the
/// components; the interactions are attached once they exist.
class Scene {
 public:
  Physics physics;
  std::shared_ptr<spdlog::logger> log;
  unsigned long long seed = 1;
  int threads = 1;
  std::filesystem::path out_dir;
  std::filesystem::path config_dir;  ///< directory of the config file: relative paths in it resolve here
  std::vector<InteractionModel*> interactions;
  double dt = 0.0;        ///< DEM time step, s
  double end_time = 0.0;  ///< planned end of the run, s

  /// Sum of the normal forces of every interaction at centre distance r (positive: repulsive), N.
  double normal_force(double r, double ri, double rj) const;
  /// The equilibrium centre distance of the combined cohesive potential: the outermost zero
  /// crossing of the normal force from repulsive to attractive. Throws when there is none.
  double contact_distance(double ri, double rj) const;
  /// Largest attractive normal force beyond contact_distance ((Fn)max of physics.md §4), N.
  double max_attraction(double ri, double rj) const;
  /// Largest surface gap at which any interaction acts, m.
  double cutoff_gap(double ri, double rj) const;
  /// Steps between events given as a strain interval (samples, frames): round(strain / (shear_rate
  /// dt)), at least 1. Without shear strain does not advance: 100 events over the run instead.
  long long strain_interval_steps(double interval_strain) const;

  /// Notes to show in the log and record in summary.json ("skipped": what this scene does not need).
  std::vector<std::string> notes;
};

/// Per-pair and per-particle view handed to interactions: the pair list and the kernel-owned history.
struct PairView {
  const std::vector<Pair>& pairs;
  ContactHistory& history;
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
  /// One call per step: add the contribution of every pair to the accumulator.
  virtual void add_forces(const ParticleState& s, PairView pairs, ForceAccumulator& acc, const Clock& c) = 0;
  virtual void summary(nlohmann::json&) const {}
};

class FlowModel {
 public:
  virtual ~FlowModel() = default;
  virtual unsigned hooks() const { return kHookForce; }
  virtual void setup(const Scene&, const ParticleState&) {}
  /// One call per step: hydrodynamic force and torque (for a resolved fluid: advance the fluid).
  virtual void add_forces(const ParticleState& s, ForceAccumulator& acc, const Clock& c) = 0;
  virtual void post_integrate(const ParticleState&, const Clock&) {}
  /// The undisturbed flow at x, m/s (u = gamma-dot z e_x for the study).
  virtual Eigen::Vector3d undisturbed_velocity(const Eigen::Vector3d& x) const = 0;
  /// Magnitude of the translational drag coefficient of a sphere of radius r, kg/s (0: no drag);
  /// the integrators use it for their stability bounds.
  virtual double drag_coefficient(double /*r*/) const { return 0.0; }
  /// Magnitude of the rotational drag coefficient, kg m^2/s (0: none).
  virtual double rotational_drag_coefficient(double /*r*/) const { return 0.0; }
  virtual void summary(nlohmann::json&) const {}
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

class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual unsigned hooks() const { return 0; }
  /// Advance positions, velocities and angular velocities by dt from the accumulated forces.
  virtual void step(ParticleState& s, const ForceAccumulator& acc, double dt) = 0;
  /// The largest stable step for these inputs, s, and a one-line statement of the bound.
  virtual double max_stable_dt(const StabilityInput& in, std::string& why) const = 0;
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
  /// Ask the loop to stop (e.g. after breakage when the config says so).
  virtual bool stop_requested() const { return false; }
  virtual void summary(nlohmann::json&) const {}
};

class Output {
 public:
  virtual ~Output() = default;
  virtual unsigned hooks() const { return kHookWrite | kHookFinish; }
  virtual void open(const Scene&, const ParticleState&, const nlohmann::json& resolved_config) = 0;
  /// Steps between writes (the loop calls write() when step % interval == 0 and at the end).
  virtual long long interval() const = 0;
  virtual void write(const ParticleState& s, const Clock& c, const PairView& pairs) = 0;
  /// Flush and close; must leave a readable file also after an error.
  virtual void finish() {}
  virtual void summary(nlohmann::json&) const {}
};

}  // namespace aggflow
