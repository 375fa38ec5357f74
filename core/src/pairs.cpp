#include "aggflow/pairs.hpp"

#include "aggflow/particles.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace aggflow {

static std::uint64_t key(const Pair& p) { return (std::uint64_t(p.i) << 32) | p.j; }

std::size_t ContactHistory::reserve(std::size_t n) {
  std::size_t offset = width_;
  width_ += n;
  return offset;
}

void ContactHistory::remap(const std::vector<Pair>& old_pairs, const std::vector<Pair>& new_pairs) {
  if (width_ == 0) return;  // no component keeps history: nothing to carry (skip what is not needed)
  std::unordered_map<std::uint64_t, std::size_t> old_index;
  old_index.reserve(old_pairs.size());
  for (std::size_t k = 0; k < old_pairs.size(); ++k) old_index.emplace(key(old_pairs[k]), k);
  std::vector<double> fresh(new_pairs.size() * width_, 0.0);
  for (std::size_t k = 0; k < new_pairs.size(); ++k) {
    auto it = old_index.find(key(new_pairs[k]));
    if (it != old_index.end() && (it->second + 1) * width_ <= data_.size())
      std::copy_n(data_.begin() + static_cast<std::ptrdiff_t>(it->second * width_), width_,
                  fresh.begin() + static_cast<std::ptrdiff_t>(k * width_));
  }
  data_.swap(fresh);
}

void NeighborList::configure(double cutoff_gap, double skin) {
  cutoff_gap_ = cutoff_gap;
  skin_ = skin;
  x_at_build_.clear();
}

bool NeighborList::covers(const ParticleState& s) const {
  if (x_at_build_.size() != s.size()) return false;
  // Valid while no particle moved more than half the skin (then no pair can have crossed from
  // beyond cutoff + skin to within cutoff).
  const double limit2 = 0.25 * skin_ * skin_;
  for (std::size_t i = 0; i < s.size(); ++i)
    if ((s.x[i] - x_at_build_[i]).squaredNorm() > limit2) return false;
  return true;
}

bool NeighborList::update(const ParticleState& s, ContactHistory& history, bool force) {
  if (!force && covers(s)) return false;
  std::vector<Pair> old = std::move(pairs_);
  build(s);
  history.remap(old, pairs_);
  x_at_build_ = s.x;
  ++rebuilds_;
  return true;
}

void ContactHistory::save(const StateArchive::Scope& a) const {
  a.put_int("width", static_cast<std::int64_t>(width_));
  a.put("rows", data_);
}

void ContactHistory::restore(const StateArchive::Scope& a) {
  if (a.integer("width") != static_cast<std::int64_t>(width_))
    throw CheckpointError(fmt::format("checkpoint: contact history of width {}, this run keeps {} per pair",
                                      a.integer("width"), width_));
  const auto& rows = a.doubles("rows");
  if (width_ > 0 && rows.size() % width_ != 0) throw CheckpointError("checkpoint: contact history rows are incomplete");
  data_ = rows;
}

void NeighborList::save(const StateArchive::Scope& a) const {
  std::vector<std::int64_t> p(2 * pairs_.size());
  for (std::size_t k = 0; k < pairs_.size(); ++k) p[2 * k] = pairs_[k].i, p[2 * k + 1] = pairs_[k].j;
  a.put("pairs", std::move(p));
  a.put("x_at_build", x_at_build_);
  a.put_int("rebuilds", static_cast<std::int64_t>(rebuilds_));
}

void NeighborList::restore(const StateArchive::Scope& a, std::size_t n) {
  const auto& p = a.ints("pairs");
  if (p.size() % 2 != 0) throw CheckpointError("checkpoint: the neighbour list is incomplete");
  std::vector<Pair> pairs(p.size() / 2);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto i = p[2 * k], j = p[2 * k + 1];
    if (i < 0 || j <= i || static_cast<std::size_t>(j) >= n)
      throw CheckpointError(fmt::format("checkpoint: neighbour pair ({}, {}) does not fit {} particles", i, j, n));
    pairs[k] = {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)};
  }
  auto x = a.vectors("x_at_build");
  if (!x.empty() && x.size() != n) throw CheckpointError("checkpoint: the neighbour list was built for another particle count");
  pairs_ = std::move(pairs);
  x_at_build_ = std::move(x);
  rebuilds_ = static_cast<std::size_t>(a.integer("rebuilds"));
}

void NeighborList::build(const ParticleState& s) {
  pairs_.clear();
  const std::size_t n = s.size();
  if (n < 2) return;
  double rmax = *std::max_element(s.radius.begin(), s.radius.end());
  const double reach = 2.0 * rmax + cutoff_gap_ + skin_;  // largest centre distance kept
  // Cell list: cells of edge `reach`; each particle checks its own and the 26 neighbour cells.
  Eigen::Vector3d lo = s.x[0], hi = s.x[0];
  for (const auto& p : s.x) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  Eigen::Vector3i dims;
  for (int d = 0; d < 3; ++d) dims[d] = std::max(1, static_cast<int>(std::floor((hi[d] - lo[d]) / reach)) + 1);
  const long ncell = long(dims[0]) * dims[1] * dims[2];
  if (ncell > long(8 * n + 64)) {
    // Very sparse: cells would cost more than they save; fall back to all pairs for tiny n only.
    dims = dims.cwiseMin(Eigen::Vector3i::Constant(static_cast<int>(std::cbrt(double(8 * n))) + 1));
  }
  auto cell_of = [&](const Eigen::Vector3d& p) {
    Eigen::Vector3i c;
    for (int d = 0; d < 3; ++d) c[d] = std::clamp(static_cast<int>((p[d] - lo[d]) / reach), 0, dims[d] - 1);
    return c;
  };
  auto index = [&](const Eigen::Vector3i& c) { return (long(c[2]) * dims[1] + c[1]) * dims[0] + c[0]; };
  std::vector<long> head(static_cast<std::size_t>(long(dims[0]) * dims[1] * dims[2]), -1), next(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    long c = index(cell_of(s.x[i]));
    next[i] = head[static_cast<std::size_t>(c)];
    head[static_cast<std::size_t>(c)] = static_cast<long>(i);
  }
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3i ci = cell_of(s.x[i]);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          Eigen::Vector3i c = ci + Eigen::Vector3i(dx, dy, dz);
          if ((c.array() < 0).any() || (c.array() >= dims.array()).any()) continue;
          for (long j = head[static_cast<std::size_t>(index(c))]; j >= 0; j = next[static_cast<std::size_t>(j)]) {
            if (static_cast<std::size_t>(j) <= i) continue;
            const double lim = s.radius[i] + s.radius[static_cast<std::size_t>(j)] + cutoff_gap_ + skin_;
            if ((s.x[static_cast<std::size_t>(j)] - s.x[i]).squaredNorm() <= lim * lim)
              pairs_.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
          }
        }
  }
  // Deterministic order, independent of the cell layout.
  std::sort(pairs_.begin(), pairs_.end(), [](const Pair& a, const Pair& b) { return key(a) < key(b); });
}

}  // namespace aggflow
