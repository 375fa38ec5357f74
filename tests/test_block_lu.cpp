// The overdamped integrator's block sparse LU (block_lu.hpp) against a dense solve.
#include "modules/integrators/block_lu.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <random>

using namespace aggflow::modules;

TEST_CASE("block_lu: solves a block sparse system as a dense LU does, with fill", "[overdamped]") {
  std::mt19937 g(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const std::uint32_t n : {1u, 2u, 7u, 40u}) {
    // a random tree plus a few loops (an aggregate's contact graph), listed with duplicates and both ways
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    for (std::uint32_t v = 1; v < n; ++v) pairs.emplace_back(v, std::uniform_int_distribution<std::uint32_t>(0, v - 1)(g));
    for (std::uint32_t k = 0; k + 2 < n / 4; ++k) pairs.emplace_back(g() % n, g() % n);
    if (!pairs.empty()) pairs.push_back(pairs.front()), pairs.emplace_back(pairs.back().second, pairs.back().first);
    BlockLU lu;
    lu.analyse(n, pairs);
    std::reverse(pairs.begin(), pairs.end());
    CHECK(lu.same_pattern(n, pairs));
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6 * n, 6 * n);
    const auto fill = [&](std::uint32_t i, std::uint32_t j) {
      BlockLU::Block b = BlockLU::Block::NullaryExpr([&](Eigen::Index, Eigen::Index) { return u(g); });
      if (i == j) b += 12.0 * BlockLU::Block::Identity();  // well conditioned overall
      A.block<6, 6>(6 * i, 6 * j) = b;
      lu.block(i, j) = b;
    };
    for (std::uint32_t i = 0; i < n; ++i) fill(i, i);
    for (const auto& [i, j] : pairs)
      if (i != j) fill(i, j), fill(j, i);
    REQUIRE(lu.factor());
    std::vector<BlockLU::Vec> b(n);
    Eigen::VectorXd bd(6 * n);
    for (std::uint32_t i = 0; i < n; ++i) b[i] = BlockLU::Vec::Random(), bd.segment<6>(6 * i) = b[i];
    lu.solve(b);
    const Eigen::VectorXd x = A.partialPivLu().solve(bd);
    double err = 0.0;
    for (std::uint32_t i = 0; i < n; ++i) err = std::max(err, (b[i] - x.segment<6>(6 * i)).cwiseAbs().maxCoeff());
    CHECK(err < 1e-12 * x.cwiseAbs().maxCoeff());
    INFO("n = " << n << ", blocks with fill " << lu.blocks());
    CHECK(lu.blocks() >= n + 2 * (n - 1));
  }
  SECTION("the 6x6 inverse and its condition number") {
    for (int k = 0; k < 20; ++k) {
      BlockLU::Block a = BlockLU::Block::Random(), inv;
      if (k % 2) a.row(k % 6) *= 1e-7;  // badly scaled rows: partial pivoting still inverts it
      double rcond = 0.0;
      REQUIRE(BlockLU::invert(a, inv, rcond));
      CHECK((inv * a - BlockLU::Block::Identity()).cwiseAbs().maxCoeff() < 1e-9);
      const double exact = 1.0 / (a.cwiseAbs().colwise().sum().maxCoeff() *
                                  a.inverse().cwiseAbs().colwise().sum().maxCoeff());
      CHECK(rcond == Approx(exact).epsilon(1e-8));
    }
    BlockLU::Block s = BlockLU::Block::Random(), inv;
    s.col(2) = 2.0 * s.col(4);
    double rcond = 1.0;
    CHECK((!BlockLU::invert(s, inv, rcond) || rcond < 1e-14));
  }
  SECTION("a pair outside the pattern is refused, and a singular pivot block stops the factorization") {
    BlockLU lu;
    lu.analyse(3, {{0, 1}});
    CHECK_THROWS(lu.block(0, 2));
    CHECK_FALSE(lu.same_pattern(3, {{0, 1}, {1, 2}}));
    lu.block(0, 0) = BlockLU::Block::Identity();
    lu.block(1, 1) = BlockLU::Block::Identity();
    lu.block(2, 2).setZero();
    CHECK_FALSE(lu.factor());
  }
}
