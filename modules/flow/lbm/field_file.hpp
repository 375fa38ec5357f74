#pragma once
// One file of lattice fields on a node region (docs/lbm.md, "Output"): a frame per HDF5 group
// `/fields/step_NNNNNNNNN` (datasets of shape nz ny nx [3], attributes time_s and step) and an XDMF 2
// index `<name>.xdmf` beside it that ParaView opens, rewritten after every frame so that it is always
// complete. On resume the file is reopened for appending after the frames of the checkpoint.
// The fluid fields (field_output.hpp) and the velocity perturbation (ibm/perturbation_output.hpp)
// are two such files.

#include "aggflow/hdf5.hpp"
#include "modules/flow/lbm/frame_index.hpp"
#include "modules/flow/lbm/solver.hpp"
#include "modules/flow/lbm/units.hpp"
#include "modules/flow/lbm/xdmf.hpp"

#include <fmt/format.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace aggflow::lbm {

class FieldFile {
 public:
  /// What the XDMF index shows.
  struct Index {
    std::string collection;               ///< name of the temporal collection
    std::string comment;                  ///< a comment at its top ("": none)
    std::vector<XdmfAttribute> datasets;  ///< the datasets of every frame
    bool group_path_names = false;        ///< grids named by the group path, else by its last component
  };

  /// Creates `<dir>/<name>.h5` with the file attributes creator, dx_m, dt_s, region_lo and
  /// region_hi, or with `resume` reopens it.
  FieldFile(const std::filesystem::path& dir, const std::string& name, const std::string& creator,
            const Region& region, const Grid& grid, const UnitMap& units, Index index,
            const FrameIndex* resume = nullptr);

  /// Whether the file was created (not reopened): its owner then adds its own file attributes.
  bool created() const { return created_; }
  const h5::File& h5() const { return file_; }
  const Region& region() const { return region_; }
  /// Dataset dimensions of a scalar field on the region: nz, ny, nx.
  std::vector<std::uint64_t> dims() const;

  /// One frame: `write(group)` writes its datasets into the new group, then the frame is indexed.
  template <class Write>
  void frame(long long step, double time_s, Write&& write) {
    const std::string name = fmt::format("fields/step_{:09d}", step);
    auto g = file_.group(name);
    write(g);
    g.attr("time_s", time_s);
    g.attr("step", static_cast<std::int64_t>(step));
    file_.flush();
    frames_.frames.push_back({"/" + name, time_s});
    write_xdmf();
  }

  std::size_t frames() const { return frames_.frames.size(); }
  const FrameIndex& frame_index() const { return frames_; }
  std::filesystem::path h5_path() const { return dir_ / (name_ + ".h5"); }
  std::filesystem::path xdmf_path() const { return dir_ / (name_ + ".xdmf"); }

 private:
  void write_xdmf() const;
  std::filesystem::path dir_;
  std::string name_;
  Region region_;
  Grid grid_;
  double dx_;
  Index index_;
  bool created_;
  h5::File file_;
  FrameIndex frames_;
};

}  // namespace aggflow::lbm
