#pragma once
// Lattice storage (docs/lbm.md, "Lattice"): D3Q19 populations in structure-of-arrays layout,
// slot(i, cell) = i * stride + cell, cell = (z * ny + y) * nx + x, stride >= n_cells (population_stride).
// Two copies (source and
// destination of the fused collide-and-stream step, swapped after each step), or one for the
// in-place sweep (solver.hpp, Streaming).
//
// What is stored is chosen by a storage policy:
//   Deviation<T>: g_i = f_i - w_i rho0 (rho0 = 1), in T (double or float). Values are of the order of
//                 the lattice velocity, so float keeps ~7 significant digits of u even at u ~ 1e-5.
//   Naive<T>:     f_i itself (f_i ~ w_i); in float a velocity of 1e-5 keeps only ~2 digits. Kept only to
//                 show the difference (tests/test_lbm_precision.cpp).
//   DeviationHalf: g_i in 16 bits (IEEE binary16 bits), scaled by 2^16 so that deviations from
//                 1e-9 to 0.99 are normal half numbers (11 significant bits); arithmetic in float. The
//                 scaled-FP16 storage of FluidX3D (Lehmann et al. 2022, "FP16S"): half the bytes of
//                 float, at a documented cost in accuracy (docs/lbm.md, "Precision").
// Kernels always compute with the deviation g in value_type; stored_type is what the arrays hold.

#include "modules/flow/lbm/d3q19.hpp"

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>

namespace aggflow::lbm {

struct Grid {
  int nx = 1, ny = 1, nz = 1;
  std::size_t cells() const { return static_cast<std::size_t>(nx) * ny * nz; }
  std::size_t index(int x, int y, int z) const { return (static_cast<std::size_t>(z) * ny + y) * nx + x; }
};

template <class T>
struct Deviation {
  using value_type = T;
  using stored_type = T;
  static constexpr bool deviation = true;
  [[gnu::always_inline]] static T load(T s, int /*i*/) { return s; }
  [[gnu::always_inline]] static T store(T g, int /*i*/) { return g; }
};

template <class T>
struct Naive {
  using value_type = T;
  using stored_type = T;
  static constexpr bool deviation = false;
  [[gnu::always_inline]] static T load(T s, int i) { return s - static_cast<T>(kW[i]); }
  [[gnu::always_inline]] static T store(T g, int i) { return g + static_cast<T>(kW[i]); }
};

struct DeviationHalf {
  using value_type = float;
  using stored_type = std::uint16_t;  // IEEE binary16 bits of g * 2^16
  static constexpr bool deviation = true;
  // The conversions are integer and float operations that vectorize (GCC 12 does not vectorize
  // _Float16 without AVX512-FP16). The scale 2^16 is folded into the exponent bias: a stored exponent
  // e means 2^(e - 15 - 16), i.e. float exponent e + 96; subnormals are mantissa x 2^-40 (|g| below
  // 2^-30 ~ 9e-10, down to 9e-13: the O(u^2) terms at u ~ 1e-5 live there). Rounding to nearest even;
  // overflow gives inf, NaN stays NaN (the lattice's NaN check sees it).
  [[gnu::always_inline]] static float load(std::uint16_t h, int /*i*/) {
    const std::uint32_t mag = h & 0x7fffu, sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
    std::uint32_t bits = (mag + (96u << 10)) << 13;                                    // normal
    bits = mag >= 0x7c00u ? ((mag + (112u << 10)) << 13) | 0x7f800000u : bits;         // inf, NaN
    bits = mag < 0x0400u ? std::bit_cast<std::uint32_t>(static_cast<float>(mag) * 0x1p-40f) : bits;  // subnormal, 0
    return std::bit_cast<float>(sign | bits);
  }
  [[gnu::always_inline]] static std::uint16_t store(float g, int /*i*/) {
    const std::uint32_t b = std::bit_cast<std::uint32_t>(g), mag = b & 0x7fffffffu;
    std::uint32_t h = (mag - (96u << 23) + 0x0fffu + ((mag >> 13) & 1u)) >> 13;         // normal: rebias, round even
    h = mag >= (97u << 23) && h > 0x7bffu ? 0x7c00u : h;                                // overflow: inf
    const float sub = std::bit_cast<float>(mag) * 0x1p40f + 0.5f;                       // subnormal: mantissa
    h = mag < (97u << 23) ? static_cast<std::uint32_t>(sub) : h;
    h = mag > 0x7f800000u ? 0x7e00u : h;                                                // NaN
    return static_cast<std::uint16_t>(((b >> 16) & 0x8000u) | h);
  }
};

/// 64-byte aligned array that is first touched by the OpenMP threads that will use it.
template <class T>
class AlignedArray {
 public:
  AlignedArray() = default;
  explicit AlignedArray(std::size_t n) : n_(n) {
    std::size_t bytes = ((n * sizeof(T) + 63) / 64) * 64;
    p_.reset(static_cast<T*>(std::aligned_alloc(64, bytes ? bytes : 64)));
    if (!p_) throw std::bad_alloc();
  }
  T* data() { return p_.get(); }
  const T* data() const { return p_.get(); }
  std::size_t size() const { return n_; }
  T& operator[](std::size_t i) { return p_[i]; }
  const T& operator[](std::size_t i) const { return p_[i]; }

 private:
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  std::unique_ptr<T[], Free> p_;
  std::size_t n_ = 0;
};

/// The distance in values between the starts of two directions' arrays: the cells rounded up to whole
/// cache lines and, when `pad` and an array fills at least 16 pages, further lines (at most 63, a
/// sixteenth of such an array) so that the 19 arrays start 3 lines apart modulo 4 KiB. Unpadded, a
/// lattice of 2^k cells (and 200^3 in double) starts every array at the same offset in a page, so a
/// cell's 19 lines fall into one set of the caches (docs/lbm.md, "Lattice").
inline std::size_t population_stride(std::size_t cells, std::size_t value_bytes, bool pad) {
  constexpr std::size_t kLine = 64, kLinesPerPage = 4096 / kLine, kSpacing = 3, kMinPages = 16;
  std::size_t lines = (cells * value_bytes + kLine - 1) / kLine;
  if (pad && lines >= kMinPages * kLinesPerPage) lines += (kSpacing + kLinesPerPage - lines % kLinesPerPage) % kLinesPerPage;
  return lines * kLine / value_bytes;
}

/// The population arrays of a lattice: two (source and destination of a push step, swapped after each
/// step) or one (the in-place sweep, where dst() is src()). Slots are indices into an array,
/// slot(i, cell) = i * stride() + cell.
template <class Storage>
class Populations {
 public:
  using T = typename Storage::stored_type;
  using V = typename Storage::value_type;
  /// pad: pad the arrays of the one in-place lattice apart (population_stride); two lattices stay
  /// packed, where padding measured slower (studies/benchmarks/lbm.md, "Padding").
  Populations(const Grid& g, bool two, bool pad)
      : grid_(g), two_(two), stride_(population_stride(g.cells(), sizeof(T), pad && !two)), a_(kQ * stride_),
        b_(two ? kQ * stride_ : 0) {}
  const Grid& grid() const { return grid_; }
  std::size_t stride() const { return stride_; }
  bool two() const { return two_; }
  T* src() { return cur_ ? b_.data() : a_.data(); }
  T* dst() { return two_ && !cur_ ? b_.data() : a_.data(); }
  const T* src() const { return cur_ ? b_.data() : a_.data(); }
  void swap() { cur_ = two_ && !cur_; }
  /// The deviation g_i held in slot k of the current lattice, as double (i: its direction, which the
  /// naive storage needs).
  double g(std::size_t k, int i) const { return static_cast<double>(Storage::load(src()[k], i)); }
  void set_g(std::size_t k, int i, double v) { src()[k] = Storage::store(static_cast<V>(v), i); }
  std::size_t bytes() const { return (two_ ? 2 : 1) * kQ * stride_ * sizeof(T); }

 private:
  Grid grid_;
  bool two_;
  std::size_t stride_;
  AlignedArray<T> a_, b_;
  bool cur_ = false;
};

}  // namespace aggflow::lbm
