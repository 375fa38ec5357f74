#include "modules/integrators/block_lu.hpp"

#include "aggflow/block_inverse.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace aggflow::modules {

std::vector<std::pair<std::uint32_t, std::uint32_t>> BlockLU::canonical(
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs) {
  for (auto& [i, j] : pairs)
    if (i > j) std::swap(i, j);
  pairs.erase(std::remove_if(pairs.begin(), pairs.end(), [](const auto& e) { return e.first == e.second; }),
              pairs.end());
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

bool BlockLU::same_pattern(std::size_t nodes, std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs) const {
  return nodes == order_.size() && canonical(std::move(pairs)) == pattern_;
}

void BlockLU::analyse(std::size_t nodes, std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs) {
  pattern_ = canonical(std::move(pairs));
  const auto n = static_cast<std::uint32_t>(nodes);
  std::vector<std::set<std::uint32_t>> adj(n);
  for (const auto& [i, j] : pattern_) {
    if (j >= n) throw std::out_of_range("BlockLU::analyse: a pair names a node beyond the matrix");
    adj[i].insert(j), adj[j].insert(i);
  }
  // Minimum degree (ties: the lowest label, for a deterministic order); eliminating a node joins its
  // remaining neighbours (the fill), which are its links. The nodes wait in a queue ordered by
  // (degree, label), so that an analysis costs O((n + fill) log n), not a scan of all nodes per pivot.
  order_.clear(), pos_.assign(n, 0);
  std::vector<std::vector<std::uint32_t>> later(n);  // by node: its neighbours when eliminated
  std::set<std::pair<std::size_t, std::uint32_t>> queue;
  for (std::uint32_t v = 0; v < n; ++v) queue.emplace(adj[v].size(), v);
  for (std::uint32_t p = 0; p < n; ++p) {
    const std::uint32_t best = queue.begin()->second;
    queue.erase(queue.begin());
    pos_[best] = p, order_.push_back(best);
    later[best].assign(adj[best].begin(), adj[best].end());
    for (const auto a : later[best]) {
      queue.erase({adj[a].size(), a});
      adj[a].erase(best);
      for (const auto b : later[best])
        if (b != a) adj[a].insert(b);
      queue.emplace(adj[a].size(), a);
    }
  }
  // Blocks: the diagonal ones by node, then (p, q) and (q, p) for each link.
  blocks_.assign(n, Block::Zero());
  index_.assign(n, {});
  links_.assign(n, {});
  for (std::uint32_t p = 0; p < n; ++p) {
    const std::uint32_t v = order_[p];
    for (const auto w : later[v]) {
      const auto up = static_cast<std::uint32_t>(blocks_.size());
      blocks_.push_back(Block::Zero()), blocks_.push_back(Block::Zero());
      links_[p].push_back({pos_[w], up, up + 1});
      index_[v].emplace_back(w, up), index_[w].emplace_back(v, up + 1);
    }
    std::sort(links_[p].begin(), links_[p].end(), [](const Link& a, const Link& b) { return a.q < b.q; });
  }
  for (auto& row : index_) std::sort(row.begin(), row.end());
  // The Schur updates of each position p: (q, r) -= L(q, p) U(p, r) over its links q, r.
  const auto at = [&](std::uint32_t q, std::uint32_t r) -> std::uint32_t {  // block (q, r) by positions
    if (q == r) return order_[q];
    const bool upper = q < r;
    const auto& ls = links_[upper ? q : r];
    const auto it = std::lower_bound(ls.begin(), ls.end(), upper ? r : q, [](const Link& l, std::uint32_t x) { return l.q < x; });
    return upper ? it->up : it->low;
  };
  updates_.assign(n, {});
  for (std::uint32_t p = 0; p < n; ++p)
    for (const Link& lq : links_[p])
      for (const Link& lr : links_[p]) updates_[p].push_back({at(lq.q, lr.q), lq.low, lr.up});
  dinv_.assign(n, Block::Zero());
}

void BlockLU::set_zero() {
  for (auto& b : blocks_) b.setZero();
}

BlockLU::Block& BlockLU::block(std::uint32_t i, std::uint32_t j) {
  if (i == j) return blocks_[i];
  const auto& row = index_[i];
  const auto it = std::lower_bound(row.begin(), row.end(), std::make_pair(j, std::uint32_t(0)));
  if (it == row.end() || it->first != j) throw std::logic_error("BlockLU::block: the pair is not in the pattern");
  return blocks_[it->second];
}

bool BlockLU::invert(const Block& a, Block& inv, double& rcond) { return invert_block6(a, inv, rcond); }

bool BlockLU::factor(double rcond_min) {
  for (std::size_t p = 0; p < order_.size(); ++p) {
    // Equilibrated (rows, then columns, to unit largest entry): a position's and a spin's rows and
    // columns differ by orders of magnitude, and neither the pivoting nor the condition number should
    // depend on the units. B^-1 = C (R B C)^-1 R.
    const Block& B = blocks_[order_[p]];
    const Vec rs = B.cwiseAbs().rowwise().maxCoeff().cwiseInverse();
    const Vec cs = (rs.asDiagonal() * B).cwiseAbs().colwise().maxCoeff().transpose().cwiseInverse();
    if (!rs.allFinite() || !cs.allFinite()) return false;  // a zero row or column
    Block inv;
    double rcond = 0.0;
    if (!invert(rs.asDiagonal() * B * cs.asDiagonal(), inv, rcond) || !(rcond >= rcond_min)) return false;
    dinv_[p] = cs.asDiagonal() * inv * rs.asDiagonal();
    for (const Link& l : links_[p]) blocks_[l.low] = (blocks_[l.low] * dinv_[p]).eval();  // L(q, p)
    for (const Update& u : updates_[p]) blocks_[u.qr].noalias() -= blocks_[u.qp] * blocks_[u.pr];
  }
  return true;
}

void BlockLU::solve(std::vector<Vec>& b) const {
  const std::size_t n = order_.size();
  for (std::size_t p = 0; p < n; ++p) {  // L y = b
    const Vec y = b[order_[p]];
    for (const Link& l : links_[p]) b[order_[l.q]].noalias() -= blocks_[l.low] * y;
  }
  for (std::size_t p = n; p-- > 0;) {  // U x = y
    Vec v = b[order_[p]];
    for (const Link& l : links_[p]) v.noalias() -= blocks_[l.up] * b[order_[l.q]];
    b[order_[p]].noalias() = dinv_[p] * v;
  }
}

}  // namespace aggflow::modules
