#include "modules/flow/lbm/ibm/stencil.hpp"

#include <algorithm>

namespace aggflow::lbm::ibm {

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
    for_each_stencil_node(s, d, [&](std::size_t cell, double) {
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

Moments NodeMoments::interpolate(const MarkerStencil& s, const StencilDomain& d) const {
  double rho = 0, wsum = 0;
  Eigen::Vector3d j = Eigen::Vector3d::Zero();
  for_each_stencil_node(s, d, [&](std::size_t cell, double w) {
    const auto& q = moments_[slot_[cell]];
    rho += w * q[0];
    j += w * Eigen::Vector3d(q[1], q[2], q[3]);
    wsum += w;
  });
  Moments m;
  m.rho = wsum > 0 ? rho / wsum : 1.0;
  m.j = wsum > 0 ? Eigen::Vector3d(j / wsum) : Eigen::Vector3d::Zero();
  return m;
}

Eigen::Vector3d interpolate_field(const MarkerStencil& s, const StencilDomain& d, const double* field) {
  const std::size_t n = d.cells();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  double wsum = 0;
  for_each_stencil_node(s, d, [&](std::size_t cell, double w) {
    r += w * Eigen::Vector3d(field[cell], field[n + cell], field[2 * n + cell]);
    wsum += w;
  });
  return wsum > 0 ? Eigen::Vector3d(r / wsum) : r;
}

void spread(const MarkerStencil& s, const StencilDomain& d, const Eigen::Vector3d& f, double* field) {
  const std::size_t n = d.cells();
  for_each_stencil_node(s, d, [&](std::size_t cell, double w) {
    field[cell] += w * f.x();
    field[n + cell] += w * f.y();
    field[2 * n + cell] += w * f.z();
  });
}

}  // namespace aggflow::lbm::ibm
