#pragma once
// Hydrodynamic interactions through the Rotne-Prager-Yamakawa mobility in the undisturbed simple
// shear u = gamma-dot z e_x, with the far-field disturbance of the shear by each force-free sphere
// (docs/flow.md, "rpy"). Velocities come from forces (FlowModel::mobility): an inertia-free
// integrator (overdamped) drives it; there is no per-particle linear drag form.

#include "aggflow/components.hpp"

namespace aggflow::modules {

class RpyFlow final : public FlowModel {
 public:
  static void declare(ParamDecl& d);
  RpyFlow(const Params& p, const Scene& s);
  /// No force hook: the drag is not a per-particle linear form (hooks() says so; never called).
  unsigned hooks() const override { return 0; }
  void setup(const Scene& s, const ParticleState& state) override;
  void add_forces(const ParticleState&, ForceAccumulator&, const Clock&) const override {}
  bool has_mobility() const override { return true; }
  void mobility(const ParticleState& s, const std::vector<Eigen::Vector3d>& F, const std::vector<Eigen::Vector3d>& T,
                Motion& out) const override;
  Eigen::Vector3d undisturbed_velocity(const Eigen::Vector3d& x) const override;
  double drag_coefficient(double r) const override;
  double rotational_drag_coefficient(double r) const override;
  void summary(nlohmann::json& j) const override;

  /// The imposed rate of strain E and rotation of the undisturbed shear.
  Eigen::Matrix3d strain_rate() const;
  /// The forces that hold the spheres in the rigid-body motion of the shear about their centroid,
  /// summed magnitudes, over those of free draining (validation `shielding`; lbm_ibm's warm-up
  /// reports the resolved value of the same motion).
  double rigid_motion_shielding(const ParticleState& s) const;

 private:
  nlohmann::json validation_result(const ParticleState& s) const;

  double mu_, shear_rate_, radius_;
  bool shear_disturbance_;
  std::string validation_;
  Eigen::Vector3d validation_direction_;
  double validation_tolerance_ = -1.0, validation_reference_ = -1.0;
  nlohmann::json validation_json_;
};

}  // namespace aggflow::modules
