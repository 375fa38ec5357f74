#include "modules/flow/lbm/lattice_registry.hpp"

#include "modules/flow/lbm/solver_kernel.hpp"

namespace aggflow::lbm {

namespace {

CollisionTable& collision_table() {
  static CollisionTable t = [] {
    CollisionTable c("collision operator");
    // the nine built-in kernels (3 operators x 3 storages) are instantiated here
    c.add({"eggels_somers", "regularized: relax the momentum flux, discard the ghost moments (Eggels & Somers 1995)",
           "built-in", {}, &make_solver_with<EggelsSomers>});
    c.add({"bgk", "single relaxation time, Guo forcing", "built-in", {}, &make_solver_with<Bgk>});
    c.add({"trt", "two relaxation times (trt_magic), Guo forcing split into even and odd parts", "built-in", {},
           &make_solver_with<Trt>});
    return c;
  }();
  return t;
}

BoundaryTable& boundary_table() {
  static BoundaryTable t = [] {
    BoundaryTable b("boundary");
    register_builtin_boundaries(b);
    return b;
  }();
  return t;
}

}  // namespace

const CollisionTable& collision_operators() { return collision_table(); }
const BoundaryTable& lattice_boundaries() { return boundary_table(); }

void add_collision_factory(const Registries& r, const std::string& name, const std::string& summary,
                           SolverFactory create) {
  collision_table().add({name, summary, r.current_origin(), r.current_library(), create});
}

void add_boundary(const Registries& r, const std::string& name, const std::string& summary,
                  std::shared_ptr<const LatticeBoundary> boundary) {
  boundary_table().add({name, summary, r.current_origin(), r.current_library(), std::move(boundary)});
}

}  // namespace aggflow::lbm
