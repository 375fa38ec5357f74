#pragma once
// The 3x3x3 Roma stencil of a marker on the lattice (docs/ibm.md, "Kernel"): the one visitor of its
// nodes, and the three things done with it, interpolation of the node moments, interpolation of the
// force field and spreading of a force. Lattice units (dx = 1, node k at coordinate k).
//
// Periodic in x and y (and z when the lattice is periodic in z); next to a z wall the part of the
// stencil beyond it is dropped, and the interpolations are renormalised by the weights inside.
//
// When the lattice is split over MPI ranks (slabs along y), each rank visits only the stencil nodes
// of its rows: spreading writes its own cells, and an interpolation is summed per stencil row (the
// three y rows of a stencil), so that a rank that needs a marker takes each row's sum from the one
// rank holding the row and has the same value on every rank and for every number of ranks (RowSums).

#include "modules/flow/lbm/ibm/roma_kernel.hpp"
#include "modules/flow/lbm/lattice.hpp"
#include "modules/flow/lbm/solver.hpp"

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace aggflow::lbm::ibm {

/// The stencil of one marker: the three nodes and weights along each axis.
struct MarkerStencil {
  Stencil1D x, y, z;
};

/// The stencil of a marker at lattice coordinates `pos`.
inline MarkerStencil stencil_at(const Eigen::Vector3d& pos) {
  return {roma_stencil(pos.x()), roma_stencil(pos.y()), roma_stencil(pos.z())};
}

/// Lattice coordinates of a physical position (node k at k, the domain centred on the origin).
inline Eigen::Vector3d lattice_position(const Eigen::Vector3d& x, double dx, const Grid& g) {
  return x / dx + Eigen::Vector3d(0.5 * g.nx - 0.5, 0.5 * g.ny - 0.5, 0.5 * g.nz - 0.5);
}

/// The lattice the stencils lie on: the whole grid, and the rows of it this rank holds.
struct StencilDomain {
  Grid grid;                 ///< the whole lattice
  bool periodic_z = false;
  Grid storage;              ///< what this rank stores (its rows and ghost rows; the whole grid on one rank)
  int y_begin = 0, y_end = 0, ghost = 0;
  bool split = false;
  std::size_t cells() const { return storage.cells(); }
  std::size_t cell(int x, int y, int z) const { return storage.index(x, y - y_begin + ghost, z); }
};

/// The domain of a solver's lattice.
StencilDomain stencil_domain(const LatticeSolver& s);

inline int wrap(int i, int n) {
  i %= n;
  return i < 0 ? i + n : i;
}

/// Visit the nodes of a stencil with non-zero weight that this rank holds: f(cell, w, b), b the
/// stencil row (0..2 along y); z slowest, x fastest.
template <class F>
inline void for_each_stencil_node(const MarkerStencil& s, const StencilDomain& d, F&& f) {
  const Grid& g = d.grid;
  for (int c = 0; c < 3; ++c) {
    int z = s.z.first + c;
    if (d.periodic_z) z = wrap(z, g.nz);
    else if (z < 0 || z >= g.nz) continue;
    for (int b = 0; b < 3; ++b) {
      const int y = wrap(s.y.first + b, g.ny);
      if (y < d.y_begin || y >= d.y_end) continue;
      for (int a = 0; a < 3; ++a) {
        const double w = s.x.w[a] * s.y.w[b] * s.z.w[c];
        if (w == 0.0) continue;
        f(d.cell(wrap(s.x.first + a, g.nx), y, z), w, b);
      }
    }
  }
}

/// The sum of a stencil's weights inside the lattice (all ranks' nodes: it depends on z only).
double weight_sum(const MarkerStencil& s, const StencilDomain& d);

/// An interpolation summed per stencil row: v[b][k] is row b's sum of component k. This rank's rows
/// only; the other rows come from the ranks holding them, and total() sums the rows in a fixed order.
template <int K>
struct RowSums {
  double v[3][K] = {};
  double total(int k) const { return (v[0][k] + v[1][k]) + v[2][k]; }
};

/// Density and bare momentum j = sum_i f_i c_i, of a node or interpolated to a marker.
struct Moments {
  double rho = 1;
  Eigen::Vector3d j = Eigen::Vector3d::Zero();
};

/// The moments of the nodes under all stencils of one lattice step, each node computed once:
/// neighbouring markers share most of their 27 nodes (about 15 stencils per node at the default
/// marker spacing; studies/benchmarks/ibm.md).
class NodeMoments {
 public:
  /// Collect the distinct cells under `stencils` (in first-visit order) and compute their moments
  /// from the solver's current populations; the cells of the previous call become previous_cells().
  void gather(const LatticeSolver& solver, const StencilDomain& d, const std::vector<MarkerStencil>& stencils,
              int threads);
  /// The moments rho, jx, jy, jz of the stencil's rows this rank holds (its cells gathered by the
  /// last gather()), not yet normalised.
  RowSums<4> interpolate_rows(const MarkerStencil& s, const StencilDomain& d) const;
  /// The cells gathered by the last gather(), and by the one before.
  const std::vector<std::size_t>& cells() const { return cells_; }
  const std::vector<std::size_t>& previous_cells() const { return previous_cells_; }

 private:
  std::vector<std::uint32_t> slot_;      ///< per cell: index into moments_ (valid if stamped this epoch)
  std::vector<std::uint32_t> stamp_;     ///< per cell: the epoch its slot belongs to
  std::uint32_t epoch_ = 0;              ///< one per gather()
  std::vector<std::size_t> cells_, previous_cells_;
  std::vector<std::array<double, 4>> moments_;  ///< rho, jx, jy, jz of cells_
};

/// The moments at a marker from its stencil's RowSums (over every rank) and weight sum.
Moments moments_from_rows(const RowSums<4>& rows, double wsum);

/// The force field (3 blocks of `cells` doubles: x, y, z) of the stencil's rows this rank holds,
/// not yet normalised: the interpolation is sum / weight_sum over every rank's rows.
RowSums<3> interpolate_field_rows(const MarkerStencil& s, const StencilDomain& d, const double* field);

/// Spread the force f over a stencil into the force field.
void spread(const MarkerStencil& s, const StencilDomain& d, const Eigen::Vector3d& f, double* field);

}  // namespace aggflow::lbm::ibm
