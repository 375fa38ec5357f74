#pragma once
// Fluid field output (docs/lbm.md, "Output"): velocity (m/s) and density (kg/m^3) on the lattice
// nodes or a sub-region, one HDF5 group per frame, `/fields/step_NNNNNNNNN/{velocity,density}`
// (shape nz ny nx [3], attribute time_s), and an XDMF 2 index with a temporal collection that
// ParaView opens (`<name>.xdmf`, rewritten after every frame so that it is always complete).

#include "aggflow/hdf5.hpp"
#include "modules/flow/lbm/frame_index.hpp"
#include "modules/flow/lbm/solver.hpp"
#include "modules/flow/lbm/units.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace aggflow::lbm {

class FieldWriter {
 public:
  /// Creates the file, or with `resume` reopens it for appending after the frames it holds.
  FieldWriter(const std::filesystem::path& dir, const std::string& name, const Region& region, const Grid& grid,
              const UnitMap& units, const FrameIndex* resume = nullptr);
  void write(const LatticeSolver& s, long long step, double time_s);
  std::size_t frames() const { return index_.frames.size(); }
  const FrameIndex& index() const { return index_; }
  std::filesystem::path h5_path() const { return dir_ / (name_ + ".h5"); }
  std::filesystem::path xdmf_path() const { return dir_ / (name_ + ".xdmf"); }

 private:
  void write_xdmf() const;
  std::filesystem::path dir_;
  std::string name_;
  Region region_;
  Grid grid_;
  UnitMap units_;
  h5::File file_;
  FrameIndex index_;
};

}  // namespace aggflow::lbm
