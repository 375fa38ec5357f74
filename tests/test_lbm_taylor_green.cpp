// Taylor–Green vortex: decay rate 2 nu k^2 within 1 % at 32^2, second-order convergence (docs/lbm.md).
#include "modules/flow/lbm/lattice_registry.hpp"
#include "modules/flow/lbm/solver.hpp"
#include "modules/flow/lbm/validation.hpp"
#include "tests/lbm_taylor_green_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace aggflow::lbm;

using aggflow::lbm::test::tg_rate_error;

TEST_CASE("lbm: Taylor-Green decay rate within 1 % at 32^2 and second order", "[lbm]") {
  for (auto op : collision_names()) {
    const double e16 = tg_rate_error(16, op, 0.8), e32 = tg_rate_error(32, op, 0.8), e64 = tg_rate_error(64, op, 0.8);
    const double p1 = std::log2(std::abs(e16 / e32)), p2 = std::log2(std::abs(e32 / e64));
    INFO(op << ": errors " << e16 << " " << e32 << " " << e64 << ", orders " << p1 << " " << p2);
    CHECK(std::abs(e32) < 0.01);
    CHECK(p2 > 1.8);
    CHECK(p2 < 2.2);
  }
}
