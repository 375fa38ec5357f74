#pragma once
// XDMF 2 index of fields stored in HDF5: a temporal collection of uniform 3-D co-rectilinear grids
// that ParaView opens (docs/lbm.md, "Output"). Written by FieldFile (field_file.hpp) after every
// frame, atomically (temp file + rename).

#include <filesystem>
#include <string>
#include <vector>

namespace aggflow::lbm {

struct XdmfFrame {
  std::string name;   ///< grid name shown in ParaView
  std::string group;  ///< HDF5 group holding the frame's datasets
  double time;        ///< s
};

struct XdmfAttribute {
  std::string name;  ///< dataset name in each frame's group
  bool vector;       ///< 3 components per node, else scalar
};

struct XdmfMesh {
  int nx, ny, nz;
  double ox, oy, oz;  ///< position of the first node, m
  double dx;          ///< node spacing, m
};

void write_xdmf_index(const std::filesystem::path& path, const std::string& collection, const std::string& comment,
                      const std::string& h5_name, const XdmfMesh& mesh, const std::vector<XdmfFrame>& frames,
                      const std::vector<XdmfAttribute>& attributes);

}  // namespace aggflow::lbm
