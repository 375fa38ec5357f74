#pragma once
// Sparse LU of a matrix made of 6x6 blocks, one block row and column per particle (its position and
// its spin), with the pattern of the particles' pairs: the overdamped integrator's preconditioner
// (docs/integrators.md, "Solver"). Minimum-degree order of the particles (the pair graph of an
// aggregate is nearly a tree, so there is little fill), right-looking block elimination, partial
// pivoting inside each diagonal block. A scalar sparse LU (KLU) spent its time on indices: this one
// does the same arithmetic in fixed-size 6x6 products.
//
// No pivoting across blocks: the factorization refuses (factor() returns false) when a pivot block
// is ill-conditioned; the overdamped integrator then refuses the set-up, and CVODE retries with a
// smaller step.

#include <Eigen/Core>

#include <cstdint>
#include <utility>
#include <vector>

namespace aggflow::modules {

class BlockLU {
 public:
  using Block = Eigen::Matrix<double, 6, 6>;
  using Vec = Eigen::Matrix<double, 6, 1>;

  /// The pattern: `nodes` block rows, and the pairs (i, j), i != j, whose blocks (i, j) and (j, i)
  /// may be non-zero (duplicates allowed). Orders the nodes and finds the fill. Zeroes the matrix.
  void analyse(std::size_t nodes, std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs);
  /// True when analyse was called with these pairs (any order, duplicates allowed): the same pattern.
  bool same_pattern(std::size_t nodes, std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs) const;

  void set_zero();
  /// Block (i, j) for assembly; (i, j) must be in the pattern (or i == j).
  Block& block(std::uint32_t i, std::uint32_t j);

  /// LU in place. False when a pivot block's reciprocal condition number is below rcond_min (the
  /// matrix is then left partly factored: assemble it again before the next factor()).
  bool factor(double rcond_min = 1e-10);
  /// x = A^-1 b in place, b given per node.
  void solve(std::vector<Vec>& b) const;

  /// inv = a^-1 by Gauss-Jordan elimination with partial pivoting, and the reciprocal condition
  /// number 1 / (|a|_1 |a^-1|_1); false (and rcond 0) when a pivot is zero. Fixed-size and unrolled:
  /// Eigen's PartialPivLU<6x6>::inverse() goes through its general blocked triangular solves.
  static bool invert(const Block& a, Block& inv, double& rcond);

  /// Blocks, with fill (the diagonal ones included).
  std::size_t blocks() const { return blocks_.size(); }

 private:
  static std::vector<std::pair<std::uint32_t, std::uint32_t>> canonical(
      std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs);

  std::vector<std::pair<std::uint32_t, std::uint32_t>> pattern_;  // canonical pairs of the last analyse
  std::vector<std::uint32_t> order_;                              // node eliminated p-th
  std::vector<std::uint32_t> pos_;                                // elimination position of a node
  // Per eliminated position p: the later positions q it couples to, with the blocks (p, q) and (q, p).
  struct Link {
    std::uint32_t q;
    std::uint32_t up, low;  // indices of blocks (p, q) and (q, p)
  };
  std::vector<std::vector<Link>> links_;
  // The Schur updates of position p: block (q, r) -= L(q, p) U(p, r), as indices (qr, qp, pr).
  struct Update {
    std::uint32_t qr, qp, pr;
  };
  std::vector<std::vector<Update>> updates_;
  // Per node (its label): its neighbours in the filled pattern and the index of block (node, neighbour).
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> index_;
  std::vector<Block, Eigen::aligned_allocator<Block>> blocks_;  // diagonal blocks first (by node), then the rest
  std::vector<Block, Eigen::aligned_allocator<Block>> dinv_;    // inverse of each pivot block, by position
};

}  // namespace aggflow::modules
