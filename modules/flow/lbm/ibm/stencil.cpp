#include "modules/flow/lbm/ibm/stencil.hpp"

#include <algorithm>

namespace aggflow::lbm::ibm {

StencilDomain stencil_domain(const LatticeSolver& s) {
  StencilDomain d;
  d.grid = s.grid();
  d.periodic_z = s.boundary().periodic_z();
  d.storage = s.storage();
  d.y_begin = s.y_begin();
  d.y_end = s.y_end();
  d.ghost = s.split() ? 1 : 0;
  d.split = s.split();
  return d;
}

double weight_sum(const MarkerStencil& s, const StencilDomain& d) {
  double wsum = 0;
  for (int c = 0; c < 3; ++c) {
    const int z = s.z.first + c;
    if (!d.periodic_z && (z < 0 || z >= d.grid.nz)) continue;
    for (int b = 0; b < 3; ++b)
      for (int a = 0; a < 3; ++a) wsum += s.x.w[a] * s.y.w[b] * s.z.w[c];
  }
  return wsum;
}

void NodeMoments::gather(const LatticeSolver& solver, const StencilDomain& d,
                         const std::vector<MarkerStencil>& stencils, int threads) {
  if (stamp_.size() != d.cells()) {
    stamp_.assign(d.cells(), 0);
    slot_.assign(d.cells(), 0);
    epoch_ = 0;
  }
  if (++epoch_ == 0) {  // wrapped after 2^32 gathers: clear the stamps once
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    epoch_ = 1;
  }
  // the distinct cells (serial: cheap, 27 per marker)
  previous_cells_.swap(cells_);
  cells_.clear();
  for (const auto& s : stencils)
    for_each_stencil_node(s, d, [&](std::size_t cell, double, int) {
      if (stamp_[cell] == epoch_) return;
      stamp_[cell] = epoch_;
      slot_[cell] = static_cast<std::uint32_t>(cells_.size());
      cells_.push_back(cell);
    });
  // their moments, each once
  moments_.resize(cells_.size());
  const long long n = static_cast<long long>(cells_.size());
#pragma omp parallel for schedule(static) num_threads(std::max(1, threads))
  for (long long k = 0; k < n; ++k) {
    const std::size_t cell = cells_[k];
    // bare momentum j = rho u - F/2: node() adds half of the force the cell holds now, the force
    // field of the previous lattice step (the coupling clears it only after interpolating)
    double rho;
    std::array<double, 3> u;
    solver.node(cell, rho, u);
    const auto f = solver.cell_force(cell);
    moments_[k] = {rho, rho * u[0] - 0.5 * f[0], rho * u[1] - 0.5 * f[1], rho * u[2] - 0.5 * f[2]};
  }
}

RowSums<4> NodeMoments::interpolate_rows(const MarkerStencil& s, const StencilDomain& d) const {
  RowSums<4> r;
  for_each_stencil_node(s, d, [&](std::size_t cell, double w, int b) {
    const auto& q = moments_[slot_[cell]];
    for (int k = 0; k < 4; ++k) r.v[b][k] += w * q[k];
  });
  return r;
}

Moments moments_from_rows(const RowSums<4>& rows, double wsum) {
  Moments m;
  m.rho = wsum > 0 ? rows.total(0) / wsum : 1.0;
  m.j = wsum > 0 ? Eigen::Vector3d(rows.total(1) / wsum, rows.total(2) / wsum, rows.total(3) / wsum) : Eigen::Vector3d::Zero();
  return m;
}

RowSums<3> interpolate_field_rows(const MarkerStencil& s, const StencilDomain& d, const double* field) {
  const std::size_t n = d.cells();
  RowSums<3> r;
  for_each_stencil_node(s, d, [&](std::size_t cell, double w, int b) {
    r.v[b][0] += w * field[cell];
    r.v[b][1] += w * field[n + cell];
    r.v[b][2] += w * field[2 * n + cell];
  });
  return r;
}

void spread(const MarkerStencil& s, const StencilDomain& d, const Eigen::Vector3d& f, double* field) {
  const std::size_t n = d.cells();
  for_each_stencil_node(s, d, [&](std::size_t cell, double w, int) {
    field[cell] += w * f.x();
    field[n + cell] += w * f.y();
    field[2 * n + cell] += w * f.z();
  });
}

}  // namespace aggflow::lbm::ibm
