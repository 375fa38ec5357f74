#pragma once
// The `lbm_ibm` FlowModel (docs/ibm.md): the `lbm` lattice-Boltzmann fluid (owned by composition)
// two-way coupled to the particles by the momentum-exchange immersed boundary of Niu et al. (2006)
// with the 3-point regularized delta of Roma et al. (1999).
//
// Order within one lattice step (every `substeps`-th DEM step, in begin_step):
//   1. interpolate rho and the momentum j to every marker (populations of the current lattice),
//   2. marker forces F_M = 2 A_M (rho_M u_M - j_M)    (the momentum exchange of a full-way bounce-back,
//      docs/ibm.md "Marker force"), optionally corrected by further direct-forcing passes,
//   3. spread F_M into the solver's force_field() (cleared first),
//   4. collide-and-stream (LbmFlow::begin_step advances the lattice with that force),
//   5. the particle update is the integrator's: the reactions F = -sum F_M, T = -sum (x_M - x_c) x F_M
//      are held for the DEM sub-steps and enter the linear force form in add_forces (pure).
// The reaction is linear in the particle's own velocity (u_M = v + omega x r_M), so it enters the
// accumulator as beta v + gamma (beta = -2 sum A_M rho_M, exactly implicit), and the inner-fluid
// inertia as alpha. Momentum given to the particle through beta between lattice steps (recorded in
// end_step) is handed to the fluid at the next lattice step, so that fluid + particles conserve
// momentum.

#include "aggflow/components.hpp"
#include "modules/flow/lbm/ibm/markers.hpp"
#include "modules/flow/lbm/ibm/roma_kernel.hpp"
#include "modules/flow/lbm/lbm_flow.hpp"

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace aggflow::lbm::ibm {

class PerturbationWriter;

/// The linear form held over the DEM sub-steps of one lattice step, per particle (SI).
struct HeldForce {
  double alpha = 0, beta = 0, alpha_rot = 0, beta_rot = 0;
  Eigen::Vector3d gamma = Eigen::Vector3d::Zero(), gamma_rot = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();  ///< the reaction at v_ref
  Eigen::Vector3d v_ref = Eigen::Vector3d::Zero(), omega_ref = Eigen::Vector3d::Zero();
};

class LbmIbmFlow final : public FlowModel {
 public:
  static void declare(ParamDecl& d);
  LbmIbmFlow(const Params& p, const Scene& scene);
  ~LbmIbmFlow() override;

  unsigned hooks() const override { return kHookBeginStep | kHookForce | kHookCommit; }
  void setup(const Scene& scene, const ParticleState& s) override;
  void begin_step(const ParticleState& s, const Clock& c) override;
  void add_forces(const ParticleState& s, ForceAccumulator& acc, const Clock& c) const override;
  void end_step(const ParticleState& s, const Clock& c) override;
  void save(const StateArchive::Scope& a) const override;
  void restore(const StateArchive::Scope& a) override;
  std::vector<std::string> files() const override;
  void open_files(bool resume) override;
  Eigen::Vector3d undisturbed_velocity(const Eigen::Vector3d& x) const override;
  double drag_coefficient(double r) const override;
  void summary(nlohmann::json& j) const override;
  void finish() override;

  LbmFlow& lbm() { return *lbm_; }
  const LbmFlow& lbm() const { return *lbm_; }
  const std::vector<HeldForce>& held() const { return held_; }
  const std::vector<MarkerShell>& shells() const { return shells_; }
  /// Momentum (SI) given to the particles through beta and not yet handed to the fluid.
  Eigen::Vector3d owed_momentum() const;
  /// Bare lattice momentum sum_cells sum_i c_i f_i, in SI (kg m/s).
  Eigen::Vector3d fluid_momentum() const;
  /// Mean fluid velocity over every node (SI, with the half-force correction).
  Eigen::Vector3d mean_fluid_velocity() const;
  double lattice_speedup() const { return speedup_; }
  nlohmann::json validation_result() const;

 private:
  struct Marker {
    int particle = 0;
    double area = 0;
    Eigen::Vector3d offset;  ///< lattice units
    Stencil1D sx, sy, sz;
    double rho = 1;
    Eigen::Vector3d j, u, force;  ///< interpolated momentum, marker velocity, marker force (lattice)
  };
  void couple(const ParticleState& s);
  bool pert_index_wanted() const { return field_interval_ > 0 && p_.boolean("perturbation_output"); }
  void gather_node_moments();
  void interpolate_moments(Marker& m) const;
  Eigen::Vector3d interpolate_field(const Marker& m, const double* F) const;
  void spread(const Marker& m, const Eigen::Vector3d& f, double* F) const;
  void write_perturbation();

  Params p_;
  Physics phys_;      ///< the physical constants
  Scene model_scene_; ///< the scene handed to the lattice (fluid density scaled by the speed-up)
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<LbmFlow> lbm_;
  std::unique_ptr<PerturbationWriter> pert_;
  FrameIndex saved_perturbation_;  ///< the perturbation file's frames at the checkpoint, until open_files(true)
  std::filesystem::path out_dir_;
  std::vector<MarkerShell> shells_;
  std::vector<Marker> markers_;
  // Moments (rho, bare momentum j) of the nodes under the markers' stencils, computed once per
  // lattice step: neighbouring markers share most of their 27 nodes (about 15 stencils per node at
  // the default spacing), and recomputing a node's moments from its 19 populations for each was
  // a quarter of a coupled run (docs/benchmarks-ibm.md, profile).
  std::vector<std::uint32_t> node_slot_;     ///< per cell: index into node_moments_ (valid if stamped)
  std::vector<std::uint32_t> node_stamp_;    ///< per cell: the lattice step the slot belongs to
  std::vector<std::size_t> node_cells_;      ///< the cells gathered this step
  std::vector<std::size_t> prev_cells_;      ///< last step's: the only cells of the force field not 0
  bool field_cleared_ = false;               ///< the force field has been zeroed in full once
  std::vector<std::array<double, 4>> node_moments_;  ///< rho, jx, jy, jz of node_cells_
  std::uint32_t node_epoch_ = 0;
  std::vector<HeldForce> held_;
  std::vector<Eigen::Vector3d> owed_p_, owed_l_;
  bool have_held_ = false, fixed_ = false, correct_ = true;
  double speedup_ = 1, aggregate_radius_ = 0, r_lat_ = 0, inner_mass_ = 0, inner_inertia_ = 0;
  double retraction_ = 0;        ///< marker shell retraction used, dx
  double radius_error_dx_ = 0;   ///< expected hydrodynamic radius - Rp at this tau, dx
  int iterations_ = 1;
  long long field_interval_ = 0, lattice_steps_ = 0;
  std::string validation_, correction_ = "total";
  // last state seen (validation, summary)
  std::vector<Eigen::Vector3d> last_x_, last_v_, last_w_;
  // timing
  double t_lattice_ = 0, t_ibm_ = 0, t_dem_ = 0;
  long long dem_intervals_ = 0;
  std::chrono::steady_clock::time_point last_exit_{};
  bool have_exit_ = false;
  double max_marker_slip_ = 0;
};

/// The diffuse interface's hydrodynamic-radius offset R_h - R (in dx) of a sphere without marker
/// retraction, against the relaxation time: measured with the sphere-drag validation (chi = 0.5,
/// R = 2..8 dx, marker spacing 0.8 dx, one forcing pass; the same offset to +-0.01 dx at every R)
/// at tau = 0.65, 0.8, 1, 1.5 and interpolated linearly (held constant outside). The default
/// retraction is this offset at the run's tau (0.36 dx at tau = 1; docs/ibm.md, "Retraction and tau").
double hydrodynamic_offset_dx(double tau);

/// Sangani & Acrivos (1982) drag factor of a simple cubic array, K(chi) with chi = 2R/L, from the
/// series K^-1 = 1 - 1.7601 phi^1/3 + phi - 1.5593 phi^2 + 3.9799 phi^8/3 - 3.0734 phi^10/3.
double sangani_acrivos_K(double chi);
/// The tabulated values of physics.md §7 where chi is 0.125, 0.25 or 0.5, else the series.
double sangani_acrivos_reference(double chi);
/// Hydrodynamic radius: R_h with F = 6 pi mu R_h U K(2 R_h / L) (bisection), SI in, SI out.
double hydrodynamic_radius(double F, double mu, double U, double L, double R_guess);

}  // namespace aggflow::lbm::ibm
