#pragma once
// The lattice solver (docs/lbm.md): one virtual call per lattice step into a kernel templated on the
// storage (double, float as deviation, float naive, 16-bit half as scaled deviation) and the collision operator (solver_kernel.hpp);
// the operator and the z boundary are chosen by name from the tables of lattice_registry.hpp. Two
// streaming schemes (`Streaming`): fused collide-and-stream over two lattices (push: read the cell,
// collide, write each population to its neighbour), or in place on one lattice (the AA pattern:
// alternate local and swapping steps); OpenMP over the (z, y) rows. Everything here is in lattice
// units (dx = dt = rho0 = 1).
//
// Forcing (momentum per cell per step) is the sum of a uniform force, a per-layer force (one vector per
// z layer; the `stress` boundary uses it) and an optional per-cell body-force field, allocated on first
// use by force_field() (the immersed boundary writes into it before step(); it is not cleared by the
// solver).

#include "aggflow/communicator.hpp"
#include "aggflow/state_archive.hpp"
#include "modules/flow/lbm/boundaries.hpp"
#include "modules/flow/lbm/collision.hpp"
#include "modules/flow/lbm/lattice.hpp"

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace aggflow::lbm {

enum class Precision { Double, Single, SingleNaive, Half };
Precision parse_precision(const std::string& s);
const char* to_string(Precision p);

/// How a step moves the populations (docs/lbm.md, "Streaming"). TwoLattice: push from one lattice into
/// a second. InPlace: the AA pattern (Bailey et al. 2009) on one lattice; a local step collides each
/// node and writes f*_i into its own slot opp(i), the next (swapping) step reads each node's incoming
/// populations from the slots its push would write and writes its own there. Both give the same
/// populations bit for bit.
enum class Streaming { TwoLattice, InPlace };
Streaming parse_streaming(const std::string& s);
const char* to_string(Streaming s);

/// The part of the lattice this rank holds when the lattice is split over MPI ranks (docs/lbm.md,
/// "Across machines with MPI"): the rows y_begin .. y_end - 1 of the global grid (all x, all z), in
/// storage with one ghost row on each side, which the streaming step fills and the halo exchange sends
/// to the neighbours `lower` (rows below y_begin) and `upper` (rows from y_end on; periodic in y).
struct Slab {
  const Communicator* comm = nullptr;  ///< null: the lattice is not split (one rank holds all of it)
  int y_begin = 0, y_end = 0;
  int lower = 0, upper = 0;
};

struct SolverSpec {
  Grid grid;  ///< the whole lattice
  Slab slab;
  std::string collision = "eggels_somers";  ///< name in the collision table
  Precision precision = Precision::Double;
  Streaming streaming = Streaming::InPlace;
  /// Pad the in-place lattice's population arrays apart in the caches (population_stride in
  /// lattice.hpp); off only to measure what the padding gains (tools/bench/bench_lbm.cpp).
  bool pad_populations = true;
  Relaxation relax;
  BoundarySpec boundary;
  int threads = 0;  ///< 0: OpenMP default
};

/// Sums over the lattice (monitoring: drift, NaN, Mach).
struct LatticeTotals {
  double mass = 0.0;                  ///< sum of rho
  std::array<double, 3> momentum{};   ///< sum of rho u (u with the half-force correction)
  double max_u2 = 0.0;                ///< largest |u|^2
  bool finite = true;                 ///< false when any population is NaN or Inf
};

/// Density, velocity and velocity gradient (du_a/dx_b, row-major) that initialise one node.
struct NodeState {
  double rho = 1.0;
  std::array<double, 3> u{0, 0, 0};
  std::array<double, 9> grad{0, 0, 0, 0, 0, 0, 0, 0, 0};
};

/// An axis-aligned box of nodes, half-open [lo, hi).
struct Region {
  std::array<int, 3> lo{0, 0, 0}, hi{0, 0, 0};
  std::size_t count() const {
    return static_cast<std::size_t>(hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
  }
};

class LatticeSolver {
 public:
  explicit LatticeSolver(const SolverSpec& spec);
  virtual ~LatticeSolver() = default;
  LatticeSolver(const LatticeSolver&) = delete;
  LatticeSolver& operator=(const LatticeSolver&) = delete;

  /// One lattice step: collide (with the force), stream, apply the boundaries.
  virtual void step() = 0;
  /// Set every node to the regularized state of (rho, u, grad u): equilibrium plus the non-equilibrium
  /// part -3 w_i rho tau (c_i.S.c_i - tr S/3), S the strain rate; u is the physical velocity (the stored
  /// momentum is rho u - F/2).
  virtual void initialize(const std::function<NodeState(int x, int y, int z)>& state) = 0;
  /// Density and velocity (u with the half-force correction) of one node (a storage cell: cell_of()).
  virtual void node(std::size_t cell, double& rho, std::array<double, 3>& u) const = 0;
  /// Density (n) and velocity (3n, interleaved) on a region of the whole lattice, z slowest, x fastest.
  /// Split over ranks, every rank calls it and rank 0 receives the region (the others get empty vectors).
  void fields(const Region& r, std::vector<double>& rho, std::vector<double>& u) const;
  /// A rank other than 0's part in a fields() call whose result only rank 0 writes.
  void send_fields(const Region& r) const {
    std::vector<double> rho, u;
    fields(r, rho, u);
  }
  /// Sums over the whole lattice (over every rank when split; every rank calls it).
  virtual LatticeTotals totals() const = 0;
  /// Population f_i (not the deviation) of a cell, current (post-streaming) lattice.
  virtual double population(int i, std::size_t cell) const = 0;
  virtual void set_population(int i, std::size_t cell, double f) = 0;
  virtual std::size_t bytes() const = 0;
  /// Bytes this rank sends to its neighbours per lattice step (0 when not split).
  virtual std::size_t halo_bytes() const = 0;
  /// The populations bit for bit (the storage type as it is), the step count and the force field.
  virtual void save(const StateArchive::Scope& a) const = 0;
  /// Throws CheckpointError when the archive holds another grid or storage.
  virtual void restore(const StateArchive::Scope& a) = 0;

  /// The whole lattice (node coordinates are global: x, y, z of this grid).
  const Grid& grid() const { return spec_.grid; }
  /// What this rank stores: its rows plus the ghost rows when split, else the whole lattice. Cell
  /// indices (node(), population(), force_field(), cell_force(); cell_of()) are indices of this grid.
  const Grid& storage() const { return storage_; }
  bool split() const { return spec_.slab.comm != nullptr; }
  const Communicator& comm() const { return split() ? *spec_.slab.comm : serial_communicator(); }
  /// The rows of the whole lattice this rank holds: y_begin() <= y < y_end().
  int y_begin() const { return y_begin_; }
  int y_end() const { return y_end_; }
  /// The storage cell of a node this rank holds (global coordinates).
  std::size_t cell_of(int x, int y, int z) const { return storage_.index(x, y - y_begin_ + ghost_, z); }
  /// Visit every node this rank holds: f(x, y, z, cell), global coordinates, z slowest.
  template <class F>
  void for_each_node(F&& f) const {
    for (int z = 0; z < storage_.nz; ++z)
      for (int y = y_begin_; y < y_end_; ++y)
        for (int x = 0; x < storage_.nx; ++x) f(x, y, z, cell_of(x, y, z));
  }
  const SolverSpec& spec() const { return spec_; }
  const LatticeBoundary& boundary() const { return *boundary_; }
  /// Velocities of the walls at z = 0 and z = nz (lattice units; the `walls` boundary uses them).
  void set_wall_velocities(const std::array<double, 3>& bottom, const std::array<double, 3>& top);
  long long steps() const { return steps_; }
  /// Count the steps from zero again (after a warm-up of the fluid that precedes the run's time).
  void restart_step_count() { steps_ = 0; }
  double tau() const { return 1.0 / spec_.relax.omega; }

  void set_uniform_force(const std::array<double, 3>& f) { uniform_force_ = f; }
  const std::array<double, 3>& uniform_force() const { return uniform_force_; }
  /// One force per z layer (size nz), or empty.
  void set_layer_force(std::vector<std::array<double, 3>> f);
  /// The per-cell body-force field, 3 * cells doubles (x, y, z components as three blocks of `cells`);
  /// allocated (zeroed) on first call. The solver adds it to the other forces at every step.
  double* force_field();
  bool has_force_field() const { return !field_.empty(); }
  /// Total force of one cell (uniform + layer + field).
  std::array<double, 3> cell_force(std::size_t cell) const;

 protected:
  /// The density and velocity of a region whose rows this rank holds (fields() gathers them).
  virtual void fields_held(const Region& r, std::vector<double>& rho, std::vector<double>& u) const = 0;
  /// A row of populations that the halo exchange moves: direction i of node row (y, z) (storage), all x.
  struct HaloRow {
    int direction, z;
  };
  /// Where population i pushed out of storage row (y, z) lands: direction `direction` of row (y, z),
  /// at x + dx, plus `correction` (a z boundary's link, else the neighbour in y (periodic unless
  /// split) and z).
  struct RowLink {
    int direction, y, z, dx;
    double correction;
  };
  RowLink row_link(int i, int y, int z) const {
    const Grid& g = storage_;
    int yy = y + kCy[i];
    if (!split()) yy = yy < 0 ? yy + g.ny : (yy >= g.ny ? yy - g.ny : yy);
    const int zz = z + kCz[i];
    if (zz < 0 || zz >= g.nz) {
      const BoundaryLink l = boundary_->link(i, y, yy, z, zz, g, spec_.boundary);
      return {l.direction, l.y, l.z, l.shift_x ? kCx[i] : 0, l.correction};
    }
    return {i, yy, zz, kCx[i], 0.0};
  }
  /// Split over ranks: the rows held, the ghost rows and the halo lists.
  void split_rows();
  /// Error unless every link of the boundary is undone by the opposite population (the in-place sweep
  /// relies on it).
  void check_reversible() const;
  SolverSpec spec_;
  Grid storage_;
  int y_begin_ = 0, y_end_ = 0, ghost_ = 0;
  /// The rows the streaming step writes into the upper ghost row (sent up, received into the first
  /// row held) and into the lower ghost row (sent down, received into the last row held).
  std::vector<HaloRow> halo_up_, halo_down_;
  std::shared_ptr<const LatticeBoundary> boundary_;  ///< of spec_.boundary.kind
  long long steps_ = 0;
  std::array<double, 3> uniform_force_{0, 0, 0};
  std::vector<std::array<double, 3>> layer_force_;
  std::vector<double> field_;
};

/// The solver of spec.collision (Error listing the registered operators when unknown).
std::unique_ptr<LatticeSolver> make_solver(const SolverSpec& spec);

}  // namespace aggflow::lbm
