#pragma once
// The inertia-free limit of the study's equations of motion, integrated implicitly with adaptive
// steps and error control (docs/integrators.md, "overdamped"): v = u(x) + M F, omega = Omega + M_r T
// from the flow's mobility, the contact history of every law that declares a continuous form of it
// carried as state variables (aggflow/history_state.hpp), SUNDIALS
// CVODE (BDF, Hindmarsh et al. 2005) with a preconditioned Krylov solver. The step follows the slow
// dynamics, not the stiffness of the contact.

#include "aggflow/components.hpp"
#include "aggflow/history_state.hpp"

#include <memory>

namespace aggflow::modules {

class Overdamped final : public Integrator, public CarriesHistory {
 public:
  static void declare(ParamDecl& d);
  Overdamped(const Params& p, const Scene& s);
  ~Overdamped() override;

  /// Integrates over one output step of run.dt_s with as many internal steps as the error control
  /// asks for, then commits the state at its end (interpolated by CVODE).
  double advance(System& sys) override;
  double max_stable_dt(const StabilityInput& in, std::string& why) const override;
  /// output_step_strain / shear rate (run.dt_s is the output step).
  double default_dt(const Scene& s) const override;
  bool uses_mobility() const override { return true; }
  /// A checkpoint restarts the solver from the committed state (the next step), so that a resumed
  /// run continues exactly as the uninterrupted one.
  bool checkpoint_changes_run() const override { return true; }  // CVODE restarts at every checkpoint
  void save(const StateArchive::Scope& a) const override;
  void restore(const StateArchive::Scope& a) override;
  void summary(nlohmann::json& j) const override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  double output_step_strain_ = 0.01;
};

}  // namespace aggflow::modules
