#include "modules/flow/lbm/field_output.hpp"

namespace aggflow::lbm {

FieldWriter::FieldWriter(const std::filesystem::path& dir, const std::string& name, const Region& region,
                         const Grid& grid, const UnitMap& units, const FrameIndex* resume)
    : units_(units),
      file_(dir, name, "aggflow lbm", region, grid, units, {"fluid", "", {{"velocity", true}, {"density", false}}},
            resume) {}

void FieldWriter::write(const LatticeSolver& s, long long step, double time_s) {
  std::vector<double> rho, u;
  s.fields(file_.region(), rho, u);
  for (auto& r : rho) r *= units_.rho;
  const double cu = units_.dx / units_.dt;
  for (auto& v : u) v *= cu;
  auto dims = file_.dims();
  file_.frame(step, time_s, [&](const h5::Group& g) {
    g.write("velocity", {dims[0], dims[1], dims[2], 3}, u).attr("unit", std::string("m s-1"), h5::Str::Ascii);
    g.write("density", dims, rho).attr("unit", std::string("kg m-3"), h5::Str::Ascii);
  });
}

}  // namespace aggflow::lbm
