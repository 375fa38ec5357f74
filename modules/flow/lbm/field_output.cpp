#include "modules/flow/lbm/field_output.hpp"

#include "modules/flow/lbm/xdmf.hpp"

#include <fmt/format.h>

#include <fstream>

namespace aggflow::lbm {

FieldWriter::FieldWriter(const std::filesystem::path& dir, const std::string& name, const Region& region,
                         const Grid& grid, const UnitMap& units, const FrameIndex* resume)
    : dir_(dir), name_(name), region_(region), grid_(grid), units_(units),
      file_((dir / (name + ".h5")).string(), resume ? h5::File::Mode::ReadWrite : h5::File::Mode::Create) {
  if (resume) {
    index_ = *resume;
    return;
  }
  file_.attr("creator", std::string("aggflow lbm"));
  file_.attr("dx_m", units.dx);
  file_.attr("dt_s", units.dt);
  file_.attr("region_lo", std::vector<std::int64_t>{region.lo[0], region.lo[1], region.lo[2]});
  file_.attr("region_hi", std::vector<std::int64_t>{region.hi[0], region.hi[1], region.hi[2]});
  write_xdmf();
}

void FieldWriter::write(const LatticeSolver& s, long long step, double time_s) {
  std::vector<double> rho, u;
  s.fields(region_, rho, u);
  for (auto& r : rho) r *= units_.rho;
  const double cu = units_.dx / units_.dt;
  for (auto& v : u) v *= cu;
  const std::uint64_t nx = region_.hi[0] - region_.lo[0], ny = region_.hi[1] - region_.lo[1],
                      nz = region_.hi[2] - region_.lo[2];
  std::string gname = fmt::format("fields/step_{:09d}", step);
  auto g = file_.group(gname);
  g.write("velocity", {nz, ny, nx, 3}, u).attr("unit", std::string("m s-1"), h5::Str::Ascii);
  g.write("density", {nz, ny, nx}, rho).attr("unit", std::string("kg m-3"), h5::Str::Ascii);
  g.attr("time_s", time_s);
  g.attr("step", static_cast<std::int64_t>(step));
  file_.flush();
  index_.frames.push_back({"/" + gname, time_s});
  write_xdmf();
}

void FieldWriter::write_xdmf() const {
  const int nx = region_.hi[0] - region_.lo[0], ny = region_.hi[1] - region_.lo[1], nz = region_.hi[2] - region_.lo[2];
  // node (i, j, k) at x = (i + 1/2 - nx/2) dx: the domain is centred on the origin (zero-velocity plane z = 0)
  auto origin = [&](int axis, int n) { return (region_.lo[axis] + 0.5 - 0.5 * n) * units_.dx; };
  const double ox = origin(0, grid_.nx), oy = origin(1, grid_.ny), oz = origin(2, grid_.nz);
  std::vector<XdmfFrame> frames;
  for (const auto& f : index_.frames) frames.push_back({f.group.substr(f.group.rfind('/') + 1), f.group, f.time});
  write_xdmf_index(xdmf_path(), "fluid", "", name_ + ".h5", {nx, ny, nz, ox, oy, oz, units_.dx}, frames,
                   {{"velocity", true}, {"density", false}});
}

}  // namespace aggflow::lbm
