#include "modules/flow/lbm/field_file.hpp"

namespace aggflow::lbm {

FieldFile::FieldFile(const std::filesystem::path& dir, const std::string& name, const std::string& creator,
                     const Region& region, const Grid& grid, const UnitMap& units, Index index,
                     const FrameIndex* resume)
    : dir_(dir), name_(name), region_(region), grid_(grid), dx_(units.dx), index_(std::move(index)),
      created_(resume == nullptr),
      file_((dir / (name + ".h5")).string(), resume ? h5::File::Mode::ReadWrite : h5::File::Mode::Create) {
  if (resume) {
    frames_ = *resume;
    return;
  }
  file_.attr("creator", creator);
  file_.attr("dx_m", units.dx);
  file_.attr("dt_s", units.dt);
  file_.attr("region_lo", std::vector<std::int64_t>{region.lo[0], region.lo[1], region.lo[2]});
  file_.attr("region_hi", std::vector<std::int64_t>{region.hi[0], region.hi[1], region.hi[2]});
  write_xdmf();
}

std::vector<std::uint64_t> FieldFile::dims() const {
  return {static_cast<std::uint64_t>(region_.hi[2] - region_.lo[2]), static_cast<std::uint64_t>(region_.hi[1] - region_.lo[1]),
          static_cast<std::uint64_t>(region_.hi[0] - region_.lo[0])};
}

void FieldFile::write_xdmf() const {
  const int nx = region_.hi[0] - region_.lo[0], ny = region_.hi[1] - region_.lo[1], nz = region_.hi[2] - region_.lo[2];
  // node (i, j, k) at x = (i + 1/2 - nx/2) dx: the domain is centred on the origin (zero-velocity plane z = 0)
  auto origin = [&](int axis, int n) { return (region_.lo[axis] + 0.5 - 0.5 * n) * dx_; };
  const double ox = origin(0, grid_.nx), oy = origin(1, grid_.ny), oz = origin(2, grid_.nz);
  std::vector<XdmfFrame> frames;
  for (const auto& f : frames_.frames)
    frames.push_back({index_.group_path_names ? f.group : f.group.substr(f.group.rfind('/') + 1), f.group, f.time});
  write_xdmf_index(xdmf_path(), index_.collection, index_.comment, name_ + ".h5", {nx, ny, nz, ox, oy, oz, dx_}, frames,
                   index_.datasets);
}

}  // namespace aggflow::lbm
