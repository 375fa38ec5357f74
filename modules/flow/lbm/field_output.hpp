#pragma once
// Fluid field output (docs/lbm.md, "Output"): velocity (m/s) and density (kg/m^3) on the lattice
// nodes or a sub-region, one HDF5 group per frame, `/fields/step_NNNNNNNNN/{velocity,density}`
// (shape nz ny nx [3], attribute time_s), and an XDMF 2 index with a temporal collection that
// ParaView opens (`<name>.xdmf`); the file handling is FieldFile's (field_file.hpp).

#include "modules/flow/lbm/field_file.hpp"

#include <filesystem>
#include <string>

namespace aggflow::lbm {

class FieldWriter {
 public:
  /// Creates the file, or with `resume` reopens it for appending after the frames it holds.
  FieldWriter(const std::filesystem::path& dir, const std::string& name, const Region& region, const Grid& grid,
              const UnitMap& units, const FrameIndex* resume = nullptr);
  void write(const LatticeSolver& s, long long step, double time_s);
  std::size_t frames() const { return file_.frames(); }
  const FrameIndex& index() const { return file_.frame_index(); }
  std::filesystem::path h5_path() const { return file_.h5_path(); }
  std::filesystem::path xdmf_path() const { return file_.xdmf_path(); }

 private:
  UnitMap units_;
  FieldFile file_;
};

}  // namespace aggflow::lbm
