#include "modules/flow/lbm/solver.hpp"

#include "aggflow/error.hpp"
#include "modules/flow/lbm/lattice_registry.hpp"

#include <cstdlib>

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

LatticeSolver::LatticeSolver(const SolverSpec& spec)
    : spec_(spec), boundary_(lattice_boundaries().get(spec.boundary.kind).boundary) {
  if (spec.grid.nx < 1 || spec.grid.ny < 1 || spec.grid.nz < 1) throw Error("lbm: grid sizes must be >= 1");
}

void LatticeSolver::set_wall_velocities(const std::array<double, 3>& bottom, const std::array<double, 3>& top) {
  spec_.boundary.wall_bottom = bottom;
  spec_.boundary.wall_top = top;
}

void LatticeSolver::set_layer_force(std::vector<std::array<double, 3>> f) {
  if (!f.empty() && f.size() != static_cast<std::size_t>(spec_.grid.nz))
    throw Error("lbm: layer force needs one entry per z layer");
  layer_force_ = std::move(f);
}

double* LatticeSolver::force_field() {
  if (field_.empty()) field_.assign(3 * spec_.grid.cells(), 0.0);
  return field_.data();
}

std::array<double, 3> LatticeSolver::cell_force(std::size_t cell) const {
  std::array<double, 3> f = uniform_force_;
  const std::size_t n = spec_.grid.cells();
  if (!layer_force_.empty()) {
    std::size_t z = cell / (static_cast<std::size_t>(spec_.grid.nx) * spec_.grid.ny);
    for (int a = 0; a < 3; ++a) f[a] += layer_force_[z][a];
  }
  if (!field_.empty())
    for (int a = 0; a < 3; ++a) f[a] += field_[a * n + cell];
  return f;
}

namespace detail {

bool simd_avx2() {
  static const bool ok = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
                         std::getenv("AGGFLOW_LBM_NO_AVX2") == nullptr;
  return ok;
}

bool simd_avx512() {
  static const bool ok = simd_avx2() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                         __builtin_cpu_supports("avx512dq") && std::getenv("AGGFLOW_LBM_NO_AVX512") == nullptr;
  return ok;
}

}  // namespace detail

std::unique_ptr<LatticeSolver> make_solver(const SolverSpec& spec) {
  return collision_operators().get(spec.collision).create(spec);
}

}  // namespace aggflow::lbm
