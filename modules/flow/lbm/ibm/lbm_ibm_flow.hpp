#pragma once
// The `lbm_ibm` FlowModel (docs/ibm.md): the `lbm` lattice-Boltzmann fluid (owned by composition)
// two-way coupled to the particles by the momentum-exchange immersed boundary of Niu et al. (2006)
// with the 3-point regularized delta of Roma et al. (1999).
//
// Every `substeps`-th DEM step, begin_step couples (couple(), its named steps in order below) and
// then advances the lattice with the force spread into it (LbmFlow::begin_step). The reactions on
// the particles are held over the DEM sub-steps up to the next lattice step and enter the linear
// force form in add_forces (pure): F = beta v + gamma, beta = -2 sum A_M rho_M exactly implicit, the
// inner-fluid inertia as alpha. Momentum the particles receive through beta between lattice steps
// (recorded in end_step) is handed to the fluid at the next lattice step, so that fluid + particles
// conserve momentum.
//
// Split over MPI ranks, the particles stay replicated and the markers do not: each rank works on the
// markers with a stencil row in its slab and on those of the particles whose centre row it holds
// (place_markers), exchanging row sums only with the ranks that share a marker (docs/ibm.md,
// "Markers owned by rank"); every sum keeps the one-rank order, so results are those of one rank.
//
// Files: stencil.hpp (the Roma stencil: interpolation, spreading), markers.hpp (marker shells),
// validation_cases.hpp (reference values of the validation cases), perturbation_output.hpp.

#include "aggflow/components.hpp"
#include "modules/flow/lbm/ibm/markers.hpp"
#include "modules/flow/lbm/ibm/stencil.hpp"
#include "modules/flow/lbm/lbm_flow.hpp"

#include <algorithm>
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
  /// The `validation` block of summary.json for ibm_validation (validation_cases.cpp); null for none.
  nlohmann::json validation_result() const;

 private:
  /// A marker this rank works on (lattice units): one whose stencil rows this rank holds, or one of a
  /// particle it owns (docs/ibm.md, "Markers owned by rank").
  struct Marker {
    int particle = 0;
    double area = 0;                                     ///< A_M
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();    ///< r_M, from the particle's centre
    double rho = 1;                                      ///< interpolated density
    Eigen::Vector3d j = Eigen::Vector3d::Zero();         ///< interpolated bare momentum (+ half the uniform force)
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< u_M = v + omega x r_M of the forecast motion
    Eigen::Vector3d force = Eigen::Vector3d::Zero();     ///< F_M on the fluid
  };
  /// One particle's markers (every particle has the same shells), in global marker order.
  struct TemplateMarker {
    double area = 0;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  };
  /// The markers this rank shares with another rank this lattice step: indices into markers_, in
  /// global marker order; both ranks build the same lists from the replicated particle positions.
  struct Peer {
    int rank = 0;
    std::vector<int> send, receive;
    std::vector<double> send_buffer, receive_buffer;
  };
  /// What one lattice step's coupling computes per particle: lattice units unless marked SI.
  struct ParticleCoupling {
    Eigen::Vector3d force_at_rest = Eigen::Vector3d::Zero();   ///< reaction at v = omega = 0: sum 2 A_M j_M
    Eigen::Vector3d torque_at_rest = Eigen::Vector3d::Zero();  ///< sum r_M x 2 A_M j_M
    double beta_lat = 0, beta_rot_lat = 0;  ///< d(reaction)/dv, d(torque)/domega: -2 sum A_M rho_M (x 2/3 r_M^2)
    double beta = 0, beta_rot = 0;          ///< the same, SI
    double area = 0, area_r2 = 0;           ///< sum A_M, sum A_M r_M^2
    Eigen::Vector3d v = Eigen::Vector3d::Zero(), omega = Eigen::Vector3d::Zero();  ///< SI: forecast mean motion
    Eigen::Vector3d v_lat = Eigen::Vector3d::Zero(), omega_lat = Eigen::Vector3d::Zero();
  };

  // couple(): one lattice step's coupling, these steps in this order (docs/ibm.md, "One lattice step")
  void couple(const ParticleState& s);
  void place_markers(const ParticleState& s);
  void gather_node_moments();
  void interpolate();
  void write_perturbation(long long step, double time_s);
  /// Complete the per-row sums of the markers (K values per stencil row, 3K per marker of markers_):
  /// the rows this rank holds are its own, the others are copied from the ranks that hold them.
  void exchange_rows(std::vector<double>& rows, int k);
  /// The rank holding the lattice row of a lattice coordinate y (periodic); 0 when not split.
  int rank_of_row(double y) const;
  /// Per-particle sums that the owners computed (zeros elsewhere), summed over the ranks: exact.
  void sum_particle_arrays(std::vector<double>& v);
  /// -sum F_M and -sum r_M x F_M per particle (lattice units), over all of each particle's markers.
  void particle_reactions(std::vector<Eigen::Vector3d>& force, std::vector<Eigen::Vector3d>* torque);
  std::vector<Eigen::Vector3d> field_at_markers(const double* field);
  void clear_force_field(double* field);
  void linear_reaction();
  void forecast_motion(const ParticleState& s);
  void marker_forces();
  void spread_forces(double* field) const;
  void extra_forcing_passes(double* field);
  void sample_marker_slip(const double* field);
  void reactions(const ParticleState& s);
  void hand_back_owed_momentum(const ParticleState& s, double* field);
  /// Before the first DEM step: the lattice run with the markers in rigid-body motion (warmup_viscous_times).
  void warm_up(const ParticleState& s);

  int threads() const { return std::max(1, model_scene_.threads); }
  bool pert_index_wanted() const { return field_interval_ > 0 && p_.boolean("perturbation_output"); }

  Params p_;
  Physics phys_;      ///< the physical constants
  Scene model_scene_; ///< the scene handed to the lattice (fluid density scaled by the speed-up)
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<LbmFlow> lbm_;
  std::unique_ptr<PerturbationWriter> pert_;
  FrameIndex saved_perturbation_;  ///< the perturbation file's frames at the checkpoint, until open_files(true)
  std::filesystem::path out_dir_;
  /// The shell retraction (dx) at a relaxation time: flow.retraction, or the offset measured there.
  double retraction_at(double tau) const;
  /// The marker shells of a particle of r_lat lattice spacings.
  std::vector<MarkerShell> shells_at(double r_lat, double retraction) const;
  /// The work of a slab with the particles at s: its nodes plus `cost` per marker that place_markers
  /// gives the slab's rank (LbmFlow::set_slab_work).
  SlabCost slab_cost(const ParticleState& s, const UnitMap& units, const Grid& g, double cost) const;
  std::vector<MarkerShell> shells_;
  std::vector<TemplateMarker> template_;  ///< one particle's markers
  double template_extent_y_ = 0;           ///< largest |r_M . e_y| of template_
  Eigen::Vector3d area_centroid_ = Eigen::Vector3d::Zero();  ///< sum A_M r_M over template_ (hand-back)
  std::size_t particles_ = 0;
  // The markers this rank works on this lattice step, in global marker order (place_markers)
  std::vector<Marker> markers_;
  std::vector<int> first_marker_;        ///< per particle (and one past the last): its range in markers_
  std::vector<int> owner_;               ///< per particle: the rank holding its centre's row
  std::vector<int> row_rank_;            ///< per lattice row y: the rank holding it (split only)
  std::vector<Peer> peers_;              ///< the ranks this one exchanges row sums with
  std::vector<MarkerStencil> stencils_;  ///< of markers_, this lattice step
  std::vector<double> weight_sums_;      ///< each stencil's weights inside the lattice (weight_sum)
  StencilDomain domain_;
  std::vector<double> rows_;  ///< per-marker RowSums of an interpolation, summed over the ranks
  NodeMoments node_moments_;
  bool field_cleared_ = false;  ///< the force field has been zeroed in full once
  std::vector<ParticleCoupling> coupling_;
  std::vector<HeldForce> held_;
  std::vector<Eigen::Vector3d> owed_momentum_, owed_angular_momentum_;  ///< SI, per particle
  bool have_held_ = false, fixed_ = false, correct_ = true;
  double speedup_ = 1, aggregate_radius_ = 0, r_lat_ = 0, inner_mass_ = 0, inner_inertia_ = 0;
  double retraction_ = 0;        ///< marker shell retraction used, dx
  double radius_error_dx_ = 0;   ///< expected hydrodynamic radius - Rp at this tau, dx
  int iterations_ = 1;
  double hand_back_fraction_ = 0.1;
  long long field_interval_ = 0, lattice_steps_ = 0;
  std::string validation_, correction_ = "per_particle";
  // last state seen (validation, summary)
  std::vector<Eigen::Vector3d> last_x_, last_v_, last_omega_;
  // timing
  double t_lattice_ = 0, t_ibm_ = 0, t_dem_ = 0;
  double t_ibm_wait_ = 0;          ///< of t_ibm_: waiting for the row sums of other ranks
  double t_ibm_cpu_ = 0;           ///< CPU seconds of the coupling, its communication excluded
  double t_ibm_comm_cpu_ = 0;      ///< CPU seconds in the IBM's exchanges and reductions
  double local_markers_sum_ = 0, placements_ = 0;  ///< markers_.size() summed over the place_markers calls
  double sent_values_sum_ = 0, exchanges_ = 0;     ///< row-sum values sent to other ranks, over the exchanges
  nlohmann::json rank_costs_;      ///< per-rank IBM cost, gathered to rank 0 by finish()
  long long dem_intervals_ = 0;
  std::chrono::steady_clock::time_point last_exit_{};
  bool have_exit_ = false;
  double max_marker_slip_ = 0;
  // warm-up (warmup_viscous_times): lattice steps, the relative change of the particles' reactions
  // over its last tenth (how far from the quasi-steady flow it ended), and their shielding
  double warmup_viscous_times_ = 0, warmup_force_change_ = 0;
  double warmup_shielding_ = 0;  ///< resolved forces of the rigid motion over free draining's (summed magnitudes)
  long long warmup_steps_ = 0;
};

}  // namespace aggflow::lbm::ibm
