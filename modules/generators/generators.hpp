#pragma once
// Built-in generators of the initial aggregate (docs/aggregates.md).
//
//  tunable_fractal  docs/aggregates.md: spheres added one at a time, each the best of `candidates`
//                   random contacts for the target fractal dimension.
//  from_file        CSV (x,y,z[,r], metres) or the H5MD output of an earlier run.

#include "aggflow/components.hpp"
#include "aggflow/params.hpp"

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace aggflow::generators {

/// A small, portable random source (SplitMix64): the same stream on every platform and standard
/// library (std:: distributions are implementation-defined), drawn serially only.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform integer in [0, n) (rejection sampling: unbiased).
  std::uint64_t below(std::uint64_t n);
  /// Uniform direction on the unit sphere (Archimedes: z uniform in [-1, 1], azimuth uniform).
  Eigen::Vector3d direction();

 private:
  std::uint64_t s_;
};

struct FractalOptions {
  int n = 50;
  double df_target = 2.30;
  int candidates = 16;
  std::uint64_t seed = 1;
  int max_attempts_per_sphere = 100000;  ///< draws (accepted + overlapping) before giving up
  /// Evaluate candidates on several OpenMP threads only from this many spheres on (below it the
  /// fork/join costs more than the 16 overlap tests; studies/benchmarks/aggregates.md).
  long long parallel_min_spheres = 8192;
};

struct FractalResult {
  std::vector<Eigen::Vector3d> x;  ///< centres, m, centre of mass at the origin
  double df = 0.0;                 ///< Df of the final aggregate
  double rg = 0.0;                 ///< m
  long long rejected = 0;          ///< candidate draws that overlapped an existing sphere
};

/// The algorithm of docs/aggregates.md for equal spheres of radius `rp` in contact at centre distance
/// `contact` (docs/aggregates.md "Generator"). Deterministic for a seed, independent of the number
/// of OpenMP threads (random numbers are drawn serially; only candidate evaluation is parallel).
FractalResult tunable_fractal(const FractalOptions& o, double rp, double contact);

/// Seeds of the study's ten reference aggregates (N = 50, Df = 2.30 +- 0.01 at the default Rp and
/// default interactions; see docs/aggregates.md "Reference aggregates").
extern const std::array<std::uint64_t, 10> kReferenceSeeds;

/// Contact distance / Rp at which the reference aggregates are grown: the equilibrium separation of
/// the default interactions (van der Waals + Born, docs/interactions.md: gap 0.482 nm at Rp = 1 um).
/// The growth is chaotic (a 1-ulp change of the contact distance can flip a near-tie between two
/// candidates), so reference aggregates are always grown at this fixed value and then scaled
/// uniformly to the contact distance of the configured interactions: aggregate k has the same shape
/// whatever the interaction models, and every contact sits at their equilibrium separation.
inline constexpr double kReferenceContactOverRp = 2.0004823587412774;

class TunableFractal : public Generator {
 public:
  static void declare(ParamDecl& d);
  TunableFractal(const Params& p, const Scene& s);
  ParticleState generate(const Scene& scene) override;
  void summary(nlohmann::json& j) const override;

 private:
  FractalOptions opt_;
  int reference_ = 0;
  double df_tolerance_ = 0.05;
  std::string df_target_mark_;  // where df_target is given (FILE:LINE:COLUMN), for the refusal
  FractalResult last_;
  double contact_ = 0.0;
};

/// Positions (and radii, 0 where the file gives none) read from a file.
struct LoadedAggregate {
  std::vector<Eigen::Vector3d> x;
  std::vector<double> r;  ///< empty when the file has no radii
  std::string source;     ///< "file.csv" or "file.h5:/particles/aggregate/position/value[frame 3]"
};

/// CSV with a header line naming the columns x,y,z and optionally r (metres); '#' comments and
/// blank lines are skipped. Malformed content: ConfigError "FILE:LINE: ..."; unreadable: IoError.
LoadedAggregate read_csv(const std::string& path);
/// H5MD from an earlier run: /particles/aggregate/position/value [frames, N, 3], frame `frame`
/// (negative: counted from the end, -1 the last), radii from /particles/aggregate/radius if present.
LoadedAggregate read_h5md(const std::string& path, long long frame);
/// read_h5md, first tried in a forked child: a file on which the HDF5 library itself crashes is
/// refused with an IoError instead of taking the run down (from_file uses this one).
LoadedAggregate read_h5md_isolated(const std::string& path, long long frame);
/// True when the file starts with the HDF5 signature.
bool is_hdf5(const std::string& path);

class FromFile : public Generator {
 public:
  static void declare(ParamDecl& d);
  FromFile(const Params& p, const Scene& s);
  ParticleState generate(const Scene& scene) override;
  void summary(nlohmann::json& j) const override;

 private:
  std::string path_, format_;
  std::string where_ = "aggregate.path";  ///< FILE:LINE:COLUMN of the `path` key, for messages
  long long frame_ = -1;
  bool center_ = true;
  std::string source_;
  std::size_t n_ = 0;
};

}  // namespace aggflow::generators
