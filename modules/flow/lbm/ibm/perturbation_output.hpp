#pragma once
// Velocity perturbation output (docs/ibm.md, "Fields"): |v - gamma-dot z e_x| (m/s) and the vector
// v - gamma-dot z e_x on the lattice nodes (or the lbm `field_region`), one HDF5 group per frame,
// `/fields/step_NNNNNNNNN/{perturbation,velocity_perturbation}` (shape nz ny nx [3]), with the file
// attribute `iso_value_m_s` = 2 gamma-dot Rp, and an XDMF 2 index `<name>-perturbation.xdmf` that
// ParaView opens (Contour filter at iso_value_m_s); the file handling is FieldFile's.

#include "modules/flow/lbm/field_file.hpp"

#include <filesystem>
#include <string>

namespace aggflow::lbm::ibm {

class PerturbationWriter {
 public:
  /// Creates the file, or with `resume` reopens it for appending after the frames it holds.
  PerturbationWriter(const std::filesystem::path& dir, const std::string& name, const Region& region, const Grid& grid,
                     const UnitMap& units, double shear_rate, double iso_value, const FrameIndex* resume = nullptr);
  void write(const LatticeSolver& s, long long step, double time_s);
  std::size_t frames() const { return file_.frames(); }
  const FrameIndex& index() const { return file_.frame_index(); }
  std::filesystem::path h5_path() const { return file_.h5_path(); }
  std::filesystem::path xdmf_path() const { return file_.xdmf_path(); }

 private:
  Grid grid_;
  UnitMap units_;
  double shear_rate_;
  FieldFile file_;
};

}  // namespace aggflow::lbm::ibm
