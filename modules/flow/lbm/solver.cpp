#include "modules/flow/lbm/solver.hpp"

#include "aggflow/error.hpp"
#include "modules/flow/lbm/lattice_registry.hpp"
#include "modules/simd/cpu_level.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

namespace aggflow::lbm {

Precision parse_precision(const std::string& s) {
  if (s == "double") return Precision::Double;
  if (s == "single") return Precision::Single;
  if (s == "single_naive") return Precision::SingleNaive;
  if (s == "half") return Precision::Half;
  throw Error("lbm: unknown precision '" + s + "' (double, single, single_naive, half)");
}

const char* to_string(Precision p) {
  switch (p) {
    case Precision::Double: return "double";
    case Precision::Single: return "single";
    case Precision::SingleNaive: return "single_naive";
    case Precision::Half: return "half";
  }
  return "?";
}

Streaming parse_streaming(const std::string& s) {
  if (s == "aa") return Streaming::InPlace;
  if (s == "two_lattice") return Streaming::TwoLattice;
  throw Error("lbm: unknown streaming '" + s + "' (aa, two_lattice)");
}

const char* to_string(Streaming s) { return s == Streaming::InPlace ? "aa" : "two_lattice"; }

LatticeSolver::LatticeSolver(const SolverSpec& spec)
    : spec_(spec), boundary_(lattice_boundaries().get(spec.boundary.kind).boundary) {
  if (spec.grid.nx < 1 || spec.grid.ny < 1 || spec.grid.nz < 1) throw Error("lbm: grid sizes must be >= 1");
  storage_ = spec.grid;
  y_end_ = spec.grid.ny;
  if (split()) split_rows();
  if (spec.streaming == Streaming::InPlace) check_reversible();
}

void LatticeSolver::split_rows() {
  const Slab& sl = spec_.slab;
  if (sl.y_begin < 0 || sl.y_end > spec_.grid.ny || sl.y_end <= sl.y_begin) throw Error("lbm: bad slab of rows");
  y_begin_ = sl.y_begin;
  y_end_ = sl.y_end;
  ghost_ = 1;
  storage_.ny = (y_end_ - y_begin_) + 2;
  // Which populations reach a ghost row: those pushed out of the first or last row held, directly
  // or through a z boundary (which may send them to another direction or z, or back into the row).
  // The same lists hold on every rank (the boundaries do not depend on y).
  const Grid& g = storage_;
  for (int side = 0; side < 2; ++side) {
    const int cy = side == 0 ? 1 : -1;
    const int y = side == 0 ? g.ny - 2 : 1, ghost_row = side == 0 ? g.ny - 1 : 0;
    auto& list = side == 0 ? halo_up_ : halo_down_;
    for (int z = 0; z < g.nz; ++z)
      for (int i = 0; i < kQ; ++i) {
        if (kCy[i] != cy) continue;
        const RowLink l = row_link(i, y, z);
        if (l.y == ghost_row) list.push_back({l.direction, l.z});
      }
  }
}

void LatticeSolver::check_reversible() const {
  // The in-place sweep reads a node's incoming populations from the slots its push writes, which
  // holds when every link is undone by the opposite population: if i goes from row r to direction
  // d of row r' (x + dx), then opp(d) goes from r' to direction opp(i) of r (x - dx). The periodic
  // neighbours, half-way bounce-back and specular reflection all are.
  const Grid& g = storage_;
  for (int z = 0; z < g.nz; ++z)
    for (int y = ghost_; y < g.ny - ghost_; ++y)
      for (int i = 0; i < kQ; ++i) {
        const RowLink f = row_link(i, y, z);
        const RowLink b = row_link(opposite(f.direction), f.y, f.z);
        if (b.direction != opposite(i) || b.y != y || b.z != z || (f.dx + b.dx) % g.nx != 0)
          throw Error(fmt::format("lbm: boundary '{}' sends population {} of row (y {}, z {}) to direction {} of row "
                                  "(y {}, z {}), which does not lead back; flow.streaming 'aa' needs links that the "
                                  "opposite population undoes: use streaming 'two_lattice'",
                                  spec_.boundary.kind, i, y, z, f.direction, f.y, f.z));
      }
}

void LatticeSolver::fields(const Region& r, std::vector<double>& rho, std::vector<double>& u) const {
  if (!split()) return fields_held(r, rho, u);
  // This rank's rows of the region, then every rank's on rank 0, placed row by row.
  Region mine = r;
  mine.lo[1] = std::max(r.lo[1], y_begin_);
  mine.hi[1] = std::min(r.hi[1], y_end_);
  std::vector<double> my_rho, my_u;
  if (mine.hi[1] > mine.lo[1]) fields_held(mine, my_rho, my_u);
  else mine.hi[1] = mine.lo[1];
  std::vector<std::uint8_t> bytes(2 * sizeof(int) + (my_rho.size() + my_u.size()) * sizeof(double));
  std::memcpy(bytes.data(), &mine.lo[1], sizeof(int));
  std::memcpy(bytes.data() + sizeof(int), &mine.hi[1], sizeof(int));
  if (!my_rho.empty()) {  // (memcpy from an empty vector's null data is undefined even for 0 bytes)
    std::memcpy(bytes.data() + 2 * sizeof(int), my_rho.data(), my_rho.size() * sizeof(double));
    std::memcpy(bytes.data() + 2 * sizeof(int) + my_rho.size() * sizeof(double), my_u.data(), my_u.size() * sizeof(double));
  }
  std::vector<std::vector<std::uint8_t>> all;
  comm().gather(bytes, all);
  rho.clear();
  u.clear();
  if (!comm().root()) return;
  rho.resize(r.count());
  u.resize(3 * r.count());
  const int nx = r.hi[0] - r.lo[0], ny = r.hi[1] - r.lo[1], nz = r.hi[2] - r.lo[2];
  for (const auto& b : all) {
    int lo = 0, hi = 0;
    std::memcpy(&lo, b.data(), sizeof(int));
    std::memcpy(&hi, b.data() + sizeof(int), sizeof(int));
    const int rows = hi - lo;
    if (rows <= 0) continue;
    const double* br = reinterpret_cast<const double*>(b.data() + 2 * sizeof(int));
    const double* bu = br + static_cast<std::size_t>(rows) * nx * nz;
    for (int z = 0; z < nz; ++z)
      for (int y = 0; y < rows; ++y) {
        const std::size_t from = (static_cast<std::size_t>(z) * rows + y) * nx;
        const std::size_t to = (static_cast<std::size_t>(z) * ny + (y + lo - r.lo[1])) * nx;
        std::memcpy(rho.data() + to, br + from, nx * sizeof(double));
        std::memcpy(u.data() + 3 * to, bu + 3 * from, 3 * nx * sizeof(double));
      }
  }
}

void LatticeSolver::set_wall_velocities(const std::array<double, 3>& bottom, const std::array<double, 3>& top) {
  spec_.boundary.wall_bottom = bottom;
  spec_.boundary.wall_top = top;
}

void LatticeSolver::set_layer_force(std::vector<std::array<double, 3>> f) {
  if (!f.empty() && f.size() != static_cast<std::size_t>(storage_.nz))
    throw Error("lbm: layer force needs one entry per z layer");
  layer_force_ = std::move(f);
}

double* LatticeSolver::force_field() {
  if (field_.empty()) field_.assign(3 * storage_.cells(), 0.0);
  return field_.data();
}

std::array<double, 3> LatticeSolver::cell_force(std::size_t cell) const {
  std::array<double, 3> f = uniform_force_;
  const std::size_t n = storage_.cells();
  if (!layer_force_.empty()) {
    std::size_t z = cell / (static_cast<std::size_t>(storage_.nx) * storage_.ny);
    for (int a = 0; a < 3; ++a) f[a] += layer_force_[z][a];
  }
  if (!field_.empty())
    for (int a = 0; a < 3; ++a) f[a] += field_[a * n + cell];
  return f;
}

namespace detail {

bool simd_avx2() {
  static const bool ok = modules::simd::cpu_level("LBM") >= modules::simd::Level::avx2;
  return ok;
}

bool simd_avx512() {
  static const bool ok = modules::simd::cpu_level("LBM") == modules::simd::Level::avx512;
  return ok;
}

}  // namespace detail

std::unique_ptr<LatticeSolver> make_solver(const SolverSpec& spec) {
  return collision_operators().get(spec.collision).create(spec);
}

}  // namespace aggflow::lbm
