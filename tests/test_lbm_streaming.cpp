// The two streaming schemes of the lattice (docs/lbm.md, "Streaming"): the in-place AA sweep and the
// two-lattice push give the same populations bit for bit, for every storage, operator and boundary,
// with uniform, layer and per-cell forces, after an odd and an even number of steps (the AA
// pattern's two layouts); a checkpoint taken between its two steps resumes with either scheme; a
// boundary whose links the opposite population does not undo is refused for the in-place sweep; the
// in-place lattice's padded arrays sit apart in a page and give what unpadded ones give.
#include "aggflow/state_archive.hpp"
#include "modules/flow/lbm/lattice_registry.hpp"
#include "modules/flow/lbm/solver_kernel.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

using namespace aggflow;
using namespace aggflow::lbm;
using Catch::Matchers::Contains;

namespace {

/// 19 x 6 x 7: the SIMD row loop runs (17 interior columns, a remainder), odd sizes, two z faces.
SolverSpec spec(Precision p, const std::string& op, const std::string& boundary, Streaming s, int nx = 19) {
  SolverSpec sp;
  sp.grid = {nx, 6, 7};
  sp.collision = op;
  sp.precision = p;
  sp.streaming = s;
  sp.relax.omega = 1.0 / 0.7;
  sp.relax.omega_minus = trt_omega_minus(sp.relax.omega, 0.25);
  sp.boundary.kind = boundary;
  sp.boundary.wall_top = {2e-3, -1e-3, 0};
  sp.boundary.wall_bottom = {-2e-3, 5e-4, 0};
  sp.threads = 1;
  return sp;
}

/// A lattice in a disturbed, forced state: every force the solver takes.
std::unique_ptr<LatticeSolver> start(const SolverSpec& sp) {
  auto s = make_solver(sp);
  s->set_uniform_force({1e-6, -2e-6, 5e-7});
  if (sp.boundary.kind == "stress") s->set_layer_force(stress_layer_force(sp.grid.nz, 3e-6));
  double* f = s->force_field();
  const std::size_t n = s->storage().cells();
  for (std::size_t c = 0; c < n; ++c)
    for (int a = 0; a < 3; ++a) f[a * n + c] = 1e-6 * std::sin(0.37 * double(c) + a);
  s->initialize([](int x, int y, int z) {
    NodeState q;
    q.rho = 1.0 + 1e-3 * std::sin(0.7 * x + 0.3 * y);
    q.u = {1e-3 * std::sin(0.9 * z + 0.2 * x), 2e-4 * std::cos(0.5 * x), -3e-4 * std::sin(0.4 * y)};
    return q;
  });
  return s;
}

/// Bitwise equality of every population and every node's moments.
bool same_state(const LatticeSolver& a, const LatticeSolver& b) {
  bool same = true;
  a.for_each_node([&](int, int, int, std::size_t c) {
    for (int i = 0; i < kQ; ++i) {
      const double fa = a.population(i, c), fb = b.population(i, c);
      same = same && std::memcmp(&fa, &fb, sizeof fa) == 0;
    }
    double ra, rb;
    std::array<double, 3> ua, ub;
    a.node(c, ra, ua);
    b.node(c, rb, ub);
    same = same && ra == rb && ua == ub;
  });
  return same;
}

}  // namespace

TEST_CASE("lbm: the in-place AA sweep equals the two-lattice sweep bit for bit (storages, operators, boundaries)",
          "[lbm]") {
  for (auto p : {Precision::Double, Precision::Single, Precision::Half, Precision::SingleNaive})
    for (const char* op : {"eggels_somers", "bgk", "trt"})
      for (const char* bc : {"walls", "stress", "periodic"})
        for (int nx : {19, 2}) {  // nx = 2: the rows without a SIMD loop
          INFO(to_string(p) << " " << op << " " << bc << " nx " << nx);
          auto two = start(spec(p, op, bc, Streaming::TwoLattice, nx));
          auto aa = start(spec(p, op, bc, Streaming::InPlace, nx));
          CHECK(aa->bytes() < two->bytes());
          for (int k = 1; k <= 6; ++k) {
            two->step();
            aa->step();
            INFO("step " << k);
            REQUIRE(same_state(*two, *aa));
          }
          const auto ta = two->totals(), tb = aa->totals();
          CHECK(ta.mass == tb.mass);
          CHECK(ta.momentum == tb.momentum);
        }
}

TEST_CASE("lbm: the in-place sweep's accessors write where they read, between its two steps", "[lbm]") {
  auto two = start(spec(Precision::Double, "bgk", "walls", Streaming::TwoLattice));
  auto aa = start(spec(Precision::Double, "bgk", "walls", Streaming::InPlace));
  two->step();
  aa->step();  // a Local step: the populations sit in their neighbours' slots
  // a boundary node (z = 0, x = 0) and an interior one
  for (std::size_t c : {aa->storage().index(0, 2, 0), aa->storage().index(7, 3, 3)})
    for (int i = 0; i < kQ; ++i) {
      two->set_population(i, c, 0.05 + 1e-3 * i);
      aa->set_population(i, c, 0.05 + 1e-3 * i);
      CHECK(aa->population(i, c) == two->population(i, c));  // the same round trip through the deviation
    }
  two->step();
  aa->step();
  CHECK(same_state(*two, *aa));
}

TEST_CASE("lbm: a checkpoint between the AA pattern's two steps resumes with either scheme", "[lbm][checkpoint]") {
  for (auto p : {Precision::Double, Precision::Half}) {
    INFO(to_string(p));
    auto ref = start(spec(p, "eggels_somers", "stress", Streaming::TwoLattice));
    auto aa = start(spec(p, "eggels_somers", "stress", Streaming::InPlace));
    for (int k = 0; k < 3; ++k) ref->step(), aa->step();
    StateArchive arch;
    aa->save(arch.root());
    StateArchive arch_ref;
    ref->save(arch_ref.root());
    CHECK(arch == arch_ref);  // the checkpoint holds the natural layout whatever the scheme
    auto into_two = make_solver(spec(p, "eggels_somers", "stress", Streaming::TwoLattice));
    auto into_aa = make_solver(spec(p, "eggels_somers", "stress", Streaming::InPlace));
    for (auto* s : {into_two.get(), into_aa.get()}) {
      s->set_uniform_force({1e-6, -2e-6, 5e-7});
      s->set_layer_force(stress_layer_force(7, 3e-6));
      s->restore(arch.root());
    }
    for (int k = 0; k < 3; ++k) ref->step(), into_two->step(), into_aa->step();
    CHECK(same_state(*ref, *into_two));
    CHECK(same_state(*ref, *into_aa));
  }
}

namespace {
/// Sends what leaves through a z face into the rest population of the node: nothing undoes that.
class Absorbing final : public LatticeBoundary {
 public:
  BoundaryLink link(int, int y, int, int z, int, const Grid&, const BoundarySpec&) const override {
    return {0, y, z, false, 0.0};
  }
};
}  // namespace

TEST_CASE("lbm: the in-place sweep refuses a boundary whose links the opposite population does not undo", "[lbm]") {
  if (!lattice_boundaries().find("test_absorbing")) {
    Registries r;
    r.set_current_origin("test registration", nullptr);
    add_boundary(r, "test_absorbing", "test: not reversible", std::make_shared<Absorbing>());
  }
  auto sp = spec(Precision::Double, "bgk", "test_absorbing", Streaming::InPlace);
  CHECK_THROWS_WITH(make_solver(sp), Contains("boundary 'test_absorbing'") && Contains("streaming 'two_lattice'"));
  sp.streaming = Streaming::TwoLattice;
  CHECK_NOTHROW(make_solver(sp));
}

TEST_CASE("lbm: the in-place lattice's padded arrays start 3 cache lines apart in a page, and run as unpadded ones",
          "[lbm]") {
  for (std::size_t bytes : {std::size_t(8), std::size_t(4), std::size_t(2)}) {
    for (std::size_t cells : {std::size_t(18720), std::size_t(128) * 128 * 128, std::size_t(200) * 200 * 200}) {
      INFO(cells << " cells of " << bytes << " bytes");
      const std::size_t packed = population_stride(cells, bytes, false), padded = population_stride(cells, bytes, true);
      CHECK(packed >= cells);
      CHECK(packed * bytes % 64 == 0);
      CHECK(packed * bytes - cells * bytes < 64);
      if (cells * bytes < 16 * 4096) {
        CHECK(padded == packed);  // small arrays are not padded
        continue;
      }
      CHECK(padded >= packed);
      CHECK(padded - packed < 64 * 64 / bytes);
      for (std::size_t i = 0; i < std::size_t(kQ); ++i)
        CHECK(i * padded * bytes % 4096 / 64 == 3 * i);  // 19 arrays, 3 lines apart: 57 of a page's 64 lines
    }
  }
  for (auto p : {Precision::Double, Precision::Single}) {
    INFO(to_string(p));
    SolverSpec padded_spec = spec(p, "trt", "walls", Streaming::InPlace);
    padded_spec.grid = {40, 36, 13};  // 18,720 cells: arrays of 16 pages or more in double and single
    SolverSpec packed_spec = padded_spec;
    packed_spec.pad_populations = false;
    auto padded = start(padded_spec);
    auto packed = start(packed_spec);
    CHECK(padded->bytes() > packed->bytes());
    for (int k = 1; k <= 5; ++k) {
      padded->step();
      packed->step();
      REQUIRE(same_state(*padded, *packed));
    }
    StateArchive a, b;
    padded->save(a.root());
    packed->save(b.root());
    CHECK(a == b);  // a checkpoint holds the cells, not the padding
  }
}
