#include "modules/flow/lbm/ibm/perturbation_output.hpp"

#include "modules/flow/lbm/xdmf.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>

namespace aggflow::lbm::ibm {

PerturbationWriter::PerturbationWriter(const std::filesystem::path& dir, const std::string& name, const Region& region,
                                       const Grid& grid, const UnitMap& units, double shear_rate, double iso_value,
                                       const FrameIndex* resume)
    : dir_(dir), name_(name), region_(region), grid_(grid), units_(units), shear_rate_(shear_rate), iso_(iso_value),
      file_((dir / (name + ".h5")).string(), resume ? h5::File::Mode::ReadWrite : h5::File::Mode::Create) {
  if (resume) {
    index_ = *resume;
    return;
  }
  file_.attr("creator", std::string("aggflow lbm_ibm"));
  file_.attr("quantity", std::string("|v - gamma_dot z e_x| (m/s)"));
  file_.attr("iso_value_m_s", iso_value);
  file_.attr("shear_rate_1_s", shear_rate);
  file_.attr("dx_m", units.dx);
  file_.attr("dt_s", units.dt);
  file_.attr("region_lo", std::vector<std::int64_t>{region.lo[0], region.lo[1], region.lo[2]});
  file_.attr("region_hi", std::vector<std::int64_t>{region.hi[0], region.hi[1], region.hi[2]});
  write_xdmf();
}

void PerturbationWriter::write(const LatticeSolver& s, long long step, double time_s) {
  std::vector<double> rho, u;
  s.fields(region_, rho, u);
  const double cu = units_.dx / units_.dt;
  const int nx = region_.hi[0] - region_.lo[0], ny = region_.hi[1] - region_.lo[1], nz = region_.hi[2] - region_.lo[2];
  std::vector<double> mag(static_cast<std::size_t>(nx) * ny * nz), vec(3 * mag.size());
  std::size_t n = 0;
  for (int k = 0; k < nz; ++k) {
    const double z = (region_.lo[2] + k + 0.5 - 0.5 * grid_.nz) * units_.dx;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i, ++n) {
        const double dxv = u[3 * n] * cu - shear_rate_ * z, dyv = u[3 * n + 1] * cu, dzv = u[3 * n + 2] * cu;
        vec[3 * n] = dxv;
        vec[3 * n + 1] = dyv;
        vec[3 * n + 2] = dzv;
        mag[n] = std::sqrt(dxv * dxv + dyv * dyv + dzv * dzv);
      }
  }
  const std::uint64_t ux = nx, uy = ny, uz = nz;
  std::string gname = fmt::format("fields/step_{:09d}", step);
  auto g = file_.group(gname);
  g.write("perturbation", {uz, uy, ux}, mag);
  g.write("velocity_perturbation", {uz, uy, ux, 3}, vec);
  g.attr("time_s", time_s);
  g.attr("step", static_cast<std::int64_t>(step));
  file_.flush();
  index_.frames.push_back({"/" + gname, time_s});
  write_xdmf();
}

void PerturbationWriter::write_xdmf() const {
  const int nx = region_.hi[0] - region_.lo[0], ny = region_.hi[1] - region_.lo[1], nz = region_.hi[2] - region_.lo[2];
  auto origin = [&](int axis, int n) { return (region_.lo[axis] + 0.5 - 0.5 * n) * units_.dx; };
  const double ox = origin(0, grid_.nx), oy = origin(1, grid_.ny), oz = origin(2, grid_.nz);
  std::vector<XdmfFrame> frames;
  for (const auto& f : index_.frames) frames.push_back({f.group, f.group, f.time});
  write_xdmf_index(xdmf_path(), "perturbation",
                   fmt::format("iso-surface of 'perturbation' at {:.9g} m/s = 2 gamma-dot Rp", iso_), name_ + ".h5",
                   {nx, ny, nz, ox, oy, oz, units_.dx}, frames,
                   {{"perturbation", false}, {"velocity_perturbation", true}});
}

}  // namespace aggflow::lbm::ibm
