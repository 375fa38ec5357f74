#include "modules/flow/lbm/ibm/perturbation_output.hpp"

#include <fmt/format.h>

#include <cmath>

namespace aggflow::lbm::ibm {

PerturbationWriter::PerturbationWriter(const std::filesystem::path& dir, const std::string& name, const Region& region,
                                       const Grid& grid, const UnitMap& units, double shear_rate, double iso_value,
                                       const FrameIndex* resume)
    : grid_(grid), units_(units), shear_rate_(shear_rate),
      file_(dir, name, "aggflow lbm_ibm", region, grid, units,
            {"perturbation", fmt::format("iso-surface of 'perturbation' at {:.9g} m/s = 2 gamma-dot Rp", iso_value),
             {{"perturbation", false}, {"velocity_perturbation", true}}, true},
            resume) {
  if (!file_.created()) return;
  file_.h5().attr("quantity", std::string("|v - gamma_dot z e_x| (m/s)"));
  file_.h5().attr("iso_value_m_s", iso_value);
  file_.h5().attr("shear_rate_1_s", shear_rate);
}

void PerturbationWriter::write(const LatticeSolver& s, long long step, double time_s) {
  const Region& region = file_.region();
  std::vector<double> rho, u;
  s.fields(region, rho, u);
  const double cu = units_.dx / units_.dt;
  const int nx = region.hi[0] - region.lo[0], ny = region.hi[1] - region.lo[1], nz = region.hi[2] - region.lo[2];
  std::vector<double> mag(static_cast<std::size_t>(nx) * ny * nz), vec(3 * mag.size());
  std::size_t n = 0;
  for (int k = 0; k < nz; ++k) {
    const double z = (region.lo[2] + k + 0.5 - 0.5 * grid_.nz) * units_.dx;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i, ++n) {
        const double dvx = u[3 * n] * cu - shear_rate_ * z, dvy = u[3 * n + 1] * cu, dvz = u[3 * n + 2] * cu;
        vec[3 * n] = dvx;
        vec[3 * n + 1] = dvy;
        vec[3 * n + 2] = dvz;
        mag[n] = std::sqrt(dvx * dvx + dvy * dvy + dvz * dvz);
      }
  }
  auto dims = file_.dims();
  file_.frame(step, time_s, [&](const h5::Group& g) {
    g.write("perturbation", dims, mag);
    g.write("velocity_perturbation", {dims[0], dims[1], dims[2], 3}, vec);
  });
}

}  // namespace aggflow::lbm::ibm
