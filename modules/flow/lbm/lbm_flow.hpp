#pragma once
// The `lbm` FlowModel (docs/lbm.md): a resolved D3Q19 lattice-Boltzmann fluid in simple shear.
// Builds the lattice in setup(), advances it every `substeps`-th DEM step in begin_step(), checks the
// stability bounds (tau_min, mach_max) and the populations (NaN/Inf) and monitors density and
// momentum drift, writes fluid fields, and reports units, performance and (for the validation cases)
// the `validation` block in summary().
//
// Coupling API for the immersed boundary (lbm_ibm, docs/ibm.md), all in lattice units:
//   solver()        the LatticeSolver: population(i, cell), node(cell, rho, u), force_field() (the
//                   per-cell body force added in the next collision; the IBM spreads into it and
//                   clears it itself), grid(), cell index (z * ny + y) * nx + x;
//   units()         the SI <-> lattice map (force_to_si, velocity_to_lattice, ...);
//   node_position() SI position of a node (domain centred on the origin);
//   lattice_step_due() whether the next begin_step() call advances the lattice.

#include "aggflow/components.hpp"
#include "modules/flow/lbm/field_output.hpp"
#include "modules/flow/lbm/slab_partition.hpp"
#include "modules/flow/lbm/solver.hpp"
#include "modules/flow/lbm/units.hpp"
#include "modules/flow/lbm/validation.hpp"

#include <functional>
#include <memory>
#include <string>

namespace aggflow::lbm {

class LbmFlow final : public FlowModel {
 public:
  static void declare(ParamDecl& d);
  LbmFlow(const Params& p, const Scene& scene);
  ~LbmFlow() override;

  unsigned hooks() const override { return kHookBeginStep; }
  void setup(const Scene& scene, const ParticleState& s) override;
  void begin_step(const ParticleState& s, const Clock& c) override;
  /// The fluid alone exerts nothing on the particles (the immersed boundary couples them).
  void add_forces(const ParticleState&, ForceAccumulator&, const Clock&) const override {}
  void save(const StateArchive::Scope& a) const override;
  void restore(const StateArchive::Scope& a) override;
  std::vector<std::string> files() const override;
  void open_files(bool resume) override;
  Eigen::Vector3d undisturbed_velocity(const Eigen::Vector3d& x) const override;
  void summary(nlohmann::json& j) const override;
  void finish() override;

  /// Advance the lattice by one lattice step, with checks and output (begin_step calls it).
  void lattice_step();
  /// A lattice step before the run's time starts (lbm_ibm's warm-up): collide, stream and the bound
  /// checks, no field output; restart_time() then counts the run's lattice steps from zero.
  void warmup_step();
  void restart_time() { solver_->restart_step_count(); }
  /// Bound and NaN checks and drift monitoring now (also run every check_interval lattice steps).
  void check();

  LatticeSolver& solver() { return *solver_; }
  const LatticeSolver& solver() const { return *solver_; }
  const UnitMap& units() const { return units_; }
  Eigen::Vector3d node_position(int x, int y, int z) const;
  bool lattice_step_due() const { return calls_ % units_.substeps == 0; }
  double lattice_time() const { return static_cast<double>(solver_->steps()) * units_.dt; }
  /// The nodes the field output covers (`field_region` checked against the grid, or all nodes;
  /// set in setup when field_interval > 0).
  const Region& output_region() const { return field_region_; }
  nlohmann::json validation_result() const;
  /// The rows along y each rank holds (rank order), when the lattice is split; else empty.
  const std::vector<int>& slab_rows() const { return slab_rows_; }
  /// The work of a slab of rows (slab_partition.hpp), made from the units and the grid, by which
  /// setup sizes the slabs when the lattice is split and flow.slab_rows is not given; unset, the rows
  /// are split evenly. Set before setup (the immersed boundary adds its markers).
  using SlabWork = std::function<SlabCost(const UnitMap&, const Grid&)>;
  void set_slab_work(SlabWork f) { slab_work_ = std::move(f); }

 private:
  /// The rows of each rank when the run has several (setup), else nothing.
  Slab make_slab(const Communicator& comm, const Grid& grid);
  void write_fields(long long step, double time_s);
  Params p_;
  Physics phys_;
  std::shared_ptr<spdlog::logger> log_;
  std::filesystem::path out_dir_;
  UnitMap units_;
  std::unique_ptr<LatticeSolver> solver_;
  std::unique_ptr<FieldWriter> writer_;
  Region field_region_;
  std::vector<int> slab_rows_;  ///< rows per rank (summary), empty on one rank
  SlabWork slab_work_;
  FrameIndex saved_frames_;  ///< the field file's frames at the checkpoint, until open_files(true)
  std::shared_ptr<const LatticeBoundary> boundary_;  ///< of `boundary`
  double wall_u_lat_ = 0;
  long long calls_ = 0;
  long long check_interval_ = 100, field_interval_ = 0;
  LatticeTotals initial_{}, last_{};
  double max_mass_drift_ = 0, max_momentum_drift_ = 0, max_u_lat_ = 0;
  double step_seconds_ = 0;
  std::string validation_;
  DecayFit tg_fit_;
  long long tg_every_ = 1, planned_steps_ = 0;
  bool warned_drift_ = false;
};

}  // namespace aggflow::lbm
