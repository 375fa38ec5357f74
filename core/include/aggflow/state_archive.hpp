#pragma once
// The state of a run as named arrays (docs/checkpoint.md). Every stateful component writes what it
// needs to continue exactly (save) and reads it back (restore); the same archive serves an
// in-memory snapshot (a rejected step, the purity tests) and the checkpoint file (HDF5).
//
// Keys are paths ("flow/lbm/populations"); a component sees only its own prefix (scope()).
// Values are stored bit for bit: doubles, 64-bit integers, raw bytes (a float lattice), text.

#include "aggflow/error.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace aggflow {

/// A checkpoint that cannot be used: corrupt, of another build or of another config (exit 2).
class CheckpointError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 2; }
};

class StateArchive {
 public:
  using Value = std::variant<std::vector<double>, std::vector<std::int64_t>, std::vector<std::uint8_t>, std::string>;

  /// A view of the keys under `prefix/` of an archive (what one component sees).
  class Scope {
   public:
    Scope(StateArchive& a, std::string prefix) : a_(&a), prefix_(std::move(prefix)) {}
    Scope scope(const std::string& name) const { return {*a_, key(name)}; }

    void put(const std::string& name, std::vector<double> v) const { a_->values_[key(name)] = std::move(v); }
    void put(const std::string& name, std::vector<std::int64_t> v) const { a_->values_[key(name)] = std::move(v); }
    void put_bytes(const std::string& name, std::vector<std::uint8_t> v) const { a_->values_[key(name)] = std::move(v); }
    void put(const std::string& name, std::string v) const { a_->values_[key(name)] = std::move(v); }
    void put(const std::string& name, double v) const { put(name, std::vector<double>{v}); }
    void put_int(const std::string& name, std::int64_t v) const { put(name, std::vector<std::int64_t>{v}); }
    void put(const std::string& name, const std::vector<Eigen::Vector3d>& v) const;

    bool has(const std::string& name) const { return a_->values_.count(key(name)) != 0; }
    /// Readers throw CheckpointError when the key is missing, of another type or (with `n`) of
    /// another length: a checkpoint is never loaded half-way.
    const std::vector<double>& doubles(const std::string& name, std::size_t n = npos) const;
    const std::vector<std::int64_t>& ints(const std::string& name, std::size_t n = npos) const;
    const std::vector<std::uint8_t>& bytes(const std::string& name, std::size_t n = npos) const;
    const std::string& text(const std::string& name) const;
    double real(const std::string& name) const { return doubles(name, 1)[0]; }
    std::int64_t integer(const std::string& name) const { return ints(name, 1)[0]; }
    std::vector<Eigen::Vector3d> vectors(const std::string& name, std::size_t n = npos) const;

    std::string key(const std::string& name) const { return prefix_.empty() ? name : prefix_ + "/" + name; }

   private:
    template <class T>
    const T& get(const std::string& name, const char* what) const;
    StateArchive* a_;
    std::string prefix_;
  };

  static constexpr std::size_t npos = static_cast<std::size_t>(-1);

  Scope root() { return {*this, ""}; }
  /// A scope of a const archive, for reading (restore); its put() must not be used.
  Scope root() const { return {const_cast<StateArchive&>(*this), ""}; }
  Scope scope(const std::string& prefix) { return {*this, prefix}; }
  const std::map<std::string, Value>& values() const { return values_; }
  void clear() { values_.clear(); }
  bool operator==(const StateArchive& o) const { return values_ == o.values_; }
  /// The keys whose values differ between two archives (tests, diagnostics).
  std::vector<std::string> differences(const StateArchive& o) const;

  /// Write every value as a dataset (text as a string attribute) under the file's root. The file is
  /// written to `path` + ".tmp", flushed to disk and renamed: a checkpoint that exists is complete.
  void write_file(const std::filesystem::path& path) const;
  /// Read a file written by write_file. Throws CheckpointError when it is not one (corrupt,
  /// truncated, not HDF5).
  static StateArchive read_file(const std::filesystem::path& path);

 private:
  std::map<std::string, Value> values_;
};

}  // namespace aggflow
