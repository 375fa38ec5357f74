#pragma once
// Pairs and contact history (design.md: the kernel owns the contact history, keyed by the particle
// pair, kept across neighbour rebuilds).

#include "aggflow/state_archive.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace aggflow {

struct ParticleState;

struct Pair {
  std::uint32_t i, j;  ///< i < j
};

/// Per-pair values owned by the kernel. Each component that needs history gets `width` doubles
/// per pair at a fixed offset; rows follow the current pair list and are carried over by pair key
/// when the list is rebuilt. A new pair's row is zero.
class ContactHistory {
 public:
  std::size_t width() const { return width_; }
  /// Reserve `n` doubles per pair; returns the offset of the first one.
  std::size_t reserve(std::size_t n);
  double* row(std::size_t pair_index) { return data_.data() + pair_index * width_; }
  const double* row(std::size_t pair_index) const { return data_.data() + pair_index * width_; }
  /// Re-key the rows to a new pair list (old rows of pairs that remain are kept).
  void remap(const std::vector<Pair>& old_pairs, const std::vector<Pair>& new_pairs);
  void resize(std::size_t n_pairs) { data_.assign(n_pairs * width_, 0.0); }
  /// Rows for n pairs, contents unspecified where the size changes (a trial buffer that the models
  /// overwrite in full).
  void resize_rows(std::size_t n_pairs) {
    if (data_.size() != n_pairs * width_) data_.resize(n_pairs * width_);
  }
  std::size_t rows() const { return width_ == 0 ? 0 : data_.size() / width_; }
  void swap(ContactHistory& o) noexcept { data_.swap(o.data_), std::swap(width_, o.width_); }
  bool operator==(const ContactHistory& o) const { return width_ == o.width_ && data_ == o.data_; }
  void save(const StateArchive::Scope& a) const;
  /// Throws CheckpointError when the archive's width is not this history's.
  void restore(const StateArchive::Scope& a);

 private:
  std::size_t width_ = 0;
  std::vector<double> data_;
};

/// Verlet list with a skin, built with a cell list so that the cost grows linearly with N.
/// Rebuilt only when some particle has moved more than half the skin since the last build.
class NeighborList {
 public:
  /// `cutoff_gap`: largest surface gap at which any interaction acts, m; `skin`: extra margin, m.
  void configure(double cutoff_gap, double skin);
  /// Rebuild if needed; returns true when the list was rebuilt (history remapped).
  bool update(const ParticleState& s, ContactHistory& history, bool force = false);
  /// True while the list holds every pair that can interact at `s` (no particle has moved more
  /// than half the skin since the build).
  bool covers(const ParticleState& s) const;
  void save(const StateArchive::Scope& a) const;
  /// Throws CheckpointError when the archive does not fit n particles.
  void restore(const StateArchive::Scope& a, std::size_t n);
  const std::vector<Pair>& pairs() const { return pairs_; }
  std::size_t rebuilds() const { return rebuilds_; }
  double cutoff_gap() const { return cutoff_gap_; }
  double skin() const { return skin_; }

 private:
  void build(const ParticleState& s);
  double cutoff_gap_ = 0.0, skin_ = 0.0;
  std::vector<Pair> pairs_;
  std::vector<Eigen::Vector3d> x_at_build_;
  std::size_t rebuilds_ = 0;
};

}  // namespace aggflow
