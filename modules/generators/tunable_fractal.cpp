// Tunable fractal generator: docs/aggregates.md "Generator".
#include "aggflow/error.hpp"
#include "modules/generators/generators.hpp"
#include "modules/observables/morphology.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>

namespace aggflow::generators {

// Found by tools/bench/bench_generator --find-references (docs/aggregates.md "Reference
// aggregates"): the first ten seeds of 1, 2, 3, ... whose aggregate at N = 50, Df target 2.30,
// 16 candidates, contact distance kReferenceContactOverRp ends with |Df - 2.30| <= 0.005 (half
// the study's tolerance). Every seed from 1 to 10 qualifies: the greedy choice among 16 candidates
// holds Df within a few 1e-3 of the target at N = 50.
const std::array<std::uint64_t, 10> kReferenceSeeds = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};

std::uint64_t SplitMix64::below(std::uint64_t n) {
  if (n <= 1) return 0;
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t v;
  do v = next(); while (v >= limit);
  return v % n;
}

Eigen::Vector3d SplitMix64::direction() {
  const double z = 2.0 * uniform() - 1.0;
  const double phi = 2.0 * M_PI * uniform();
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {s * std::cos(phi), s * std::sin(phi), z};
}

FractalResult tunable_fractal(const FractalOptions& o, double rp, double contact) {
  if (o.n < 1) throw ConfigError("tunable_fractal", fmt::format("n = {}: needs at least one sphere", o.n));
  if (o.candidates < 1) throw ConfigError("tunable_fractal", fmt::format("candidates = {}: needs at least one", o.candidates));
  if (!(rp > 0.0) || !(contact > 0.0))
    throw ConfigError("tunable_fractal", fmt::format("radius {} m and contact distance {} m must be positive", rp, contact));

  // Work in units of Rp (positions of order 1..100): the overlap test and Rg are scale-free.
  const double d = contact / rp;                 // contact centre distance / Rp
  const double d2_min = d * d * (1.0 - 1e-12);   // "no overlap": distance >= d minus round-off
  SplitMix64 rng(o.seed);

  std::vector<Eigen::Vector3d> x;
  x.reserve(static_cast<std::size_t>(o.n));
  x.emplace_back(Eigen::Vector3d::Zero());
  Eigen::Vector3d s1 = Eigen::Vector3d::Zero();  // sum of centres
  double s2 = 0.0;                               // sum of |x|^2
  long long rejected = 0;

  struct Candidate {
    Eigen::Vector3d p;
    bool free = false;
    double score = std::numeric_limits<double>::infinity();
  };
  std::vector<Candidate> cand(static_cast<std::size_t>(o.candidates));

  for (int k = 1; k < o.n; ++k) {
    const double n_new = k + 1.0;
    std::vector<Candidate> accepted;
    accepted.reserve(cand.size());
    int draws = 0;
    while (static_cast<int>(accepted.size()) < o.candidates) {
      // Draw the missing candidates serially (the random stream does not depend on threads) ...
      const int missing = o.candidates - static_cast<int>(accepted.size());
      for (int c = 0; c < missing; ++c) {
        const auto parent = rng.below(x.size());
        cand[static_cast<std::size_t>(c)].p = x[parent] + d * rng.direction();
      }
      draws += missing;
      // ... evaluate them in parallel (overlap test against every sphere, then Df) ...
      const long long nx = static_cast<long long>(x.size());
#pragma omp parallel for schedule(static) if (nx >= o.parallel_min_spheres)
      for (int c = 0; c < missing; ++c) {
        auto& cd = cand[static_cast<std::size_t>(c)];
        bool ok = true;
        for (long long i = 0; i < nx && ok; ++i) ok = (cd.p - x[static_cast<std::size_t>(i)]).squaredNorm() >= d2_min;
        cd.free = ok;
        if (!ok) continue;
        const Eigen::Vector3d m1 = (s1 + cd.p) / n_new;
        const double rg2 = (s2 + cd.p.squaredNorm()) / n_new - m1.squaredNorm();
        const auto sol = morphology::solve_fractal_dimension(n_new, std::sqrt(std::max(rg2, 0.0)));
        // A clamped value (no root in [1, 3]) still ranks the candidate sensibly.
        const double df = std::isnan(sol.df) ? std::numeric_limits<double>::infinity() : sol.df;
        cd.score = std::abs(df - o.df_target);
      }
      // ... and keep the free ones in draw order.
      for (int c = 0; c < missing; ++c) {
        if (cand[static_cast<std::size_t>(c)].free) accepted.push_back(cand[static_cast<std::size_t>(c)]);
        else ++rejected;
      }
      if (draws > o.max_attempts_per_sphere && static_cast<int>(accepted.size()) < o.candidates)
        throw NumericalError(fmt::format("tunable_fractal: sphere {} of {}: only {} of {} candidates free after {} draws",
                                         k + 1, o.n, accepted.size(), o.candidates, draws));
    }
    // Keep the candidate whose Df is closest to the target (first in draw order on a tie).
    std::size_t best = 0;
    for (std::size_t c = 1; c < accepted.size(); ++c)
      if (accepted[c].score < accepted[best].score) best = c;
    const Eigen::Vector3d p = accepted[best].p;
    x.push_back(p);
    s1 += p;
    s2 += p.squaredNorm();
  }

  FractalResult out;
  const Eigen::Vector3d c = s1 / static_cast<double>(o.n);
  out.x.reserve(x.size());
  for (const auto& p : x) out.x.emplace_back((p - c) * rp);  // centre of mass at the origin (z = 0 plane)
  out.rg = morphology::radius_of_gyration(out.x);
  out.df = morphology::solve_fractal_dimension(o.n, out.rg / rp).value_or_nan();
  out.rejected = rejected;
  return out;
}

void TunableFractal::declare(ParamDecl& d) {
  d.integer("n", 50, "number of primary particles").min(1).max(1e6);
  d.real("df_target", 2.30, "1", "target fractal dimension of the Gmachowski relation N = S(Df)(Rg/Rp)^Df").min(1.0).max(3.0);
  d.integer("candidates", 16, "candidate contacts tried for each new sphere; the one with Df closest to df_target is kept")
      .min(1).max(10000);
  d.integer("seed", 1, "seed of the random stream (SplitMix64); same seed, same aggregate on any thread count").min(0);
  d.integer("reference", 0,
            "0: use n/df_target/candidates/seed; 1..10: the study's reference aggregate k (N = 50, Df = 2.30 +- 0.01; "
            "set from study.aggregate)")
      .min(0).max(10);
  d.real("df_tolerance", 0.05, "1",
         "largest |Df - df_target| of the aggregate grown; a larger miss is refused before the run (aggregates of "
         "fewer than 5 spheres, whose few contacts fix their Df, are not checked)")
      .positive().max(2.0);
}

TunableFractal::TunableFractal(const Params& p, const Scene& /*s*/) {
  opt_.n = static_cast<int>(p.integer("n"));
  opt_.df_target = p.real("df_target");
  opt_.candidates = static_cast<int>(p.integer("candidates"));
  opt_.seed = static_cast<std::uint64_t>(p.integer("seed"));
  reference_ = static_cast<int>(p.integer("reference"));
  df_tolerance_ = p.real("df_tolerance");
  const auto* target = p.item("df_target");
  df_target_mark_ = target ? target->mark.str() : p.block + ".df_target";
  if (reference_ > 0) {
    std::vector<Diagnostic> diags;
    auto clash = [&](const char* name, bool differs, const std::string& need) {
      if (p.given(name) && differs) {
        const auto* it = p.item(name);
        diags.push_back({it ? it->mark.str() : p.block, fmt::format("{}.{} conflicts with reference = {} (reference aggregates have {}); "
                                                                    "remove it or set reference: 0",
                                                                    p.block, name, reference_, need)});
      }
    };
    clash("n", opt_.n != 50, "n = 50");
    clash("df_target", std::abs(opt_.df_target - 2.30) > 1e-12, "df_target = 2.30");
    clash("candidates", opt_.candidates != 16, "candidates = 16");
    clash("seed", opt_.seed != kReferenceSeeds[static_cast<std::size_t>(reference_ - 1)], "a fixed seed");
    if (!diags.empty()) throw ConfigError(std::move(diags));
    opt_.n = 50;
    opt_.df_target = 2.30;
    opt_.candidates = 16;
    opt_.seed = kReferenceSeeds[static_cast<std::size_t>(reference_ - 1)];
  }
}

ParticleState TunableFractal::generate(const Scene& scene) {
  const double rp = scene.physics.particle_radius;
  contact_ = scene.contact_distance(rp, rp);
  if (reference_ > 0) {
    // Grown at the fixed reference contact distance, then scaled (see kReferenceContactOverRp).
    last_ = tunable_fractal(opt_, rp, kReferenceContactOverRp * rp);
    const double scale = contact_ / (kReferenceContactOverRp * rp);
    for (auto& p : last_.x) p *= scale;
    last_.rg = morphology::radius_of_gyration(last_.x);
    last_.df = morphology::solve_fractal_dimension(opt_.n, last_.rg / rp).value_or_nan();
  } else {
    last_ = tunable_fractal(opt_, rp, contact_);
  }
  if (reference_ > 0 && !(std::abs(last_.df - 2.30) <= 0.01) && scene.log)
    scene.log->warn("reference aggregate {}: Df = {:.4f} is outside 2.30 +- 0.01 with this contact distance ({:.4g} m); "
                    "the seeds were chosen at the default Rp and interactions", reference_, last_.df, contact_);
  if (reference_ == 0 && opt_.n >= 5 && !(std::abs(last_.df - opt_.df_target) <= df_tolerance_))
    throw ConfigError(df_target_mark_,
                      fmt::format("tunable_fractal: the aggregate grown has Df = {:.4f} at N = {}, not df_target = {:g} "
                                  "(df_tolerance {:g}); adding one sphere at a time reaches about 1.6-2.7 at N = 1000, "
                                  "a narrower range at small N (docs/aggregates.md). Choose a reachable df_target, raise "
                                  "candidates, set df_tolerance to accept this aggregate, or read one with from_file",
                                  last_.df, opt_.n, opt_.df_target, df_tolerance_));
  ParticleState s;
  for (const auto& p : last_.x) s.add_sphere(p, rp, scene.physics.particle_density);
  if (scene.log)
    scene.log->info("tunable_fractal: N = {}, Df = {:.4f}, Rg = {:.4g} m, contact distance {:.6g} m, seed {}{}", opt_.n,
                    last_.df, last_.rg, contact_, opt_.seed,
                    reference_ > 0 ? fmt::format(" (reference aggregate {})", reference_) : std::string());
  return s;
}

void TunableFractal::summary(nlohmann::json& j) const {
  j["generator"] = {{"type", "tunable_fractal"},
                    {"n", opt_.n},
                    {"df_target", opt_.df_target},
                    {"candidates", opt_.candidates},
                    {"seed", opt_.seed},
                    {"reference", reference_},
                    {"df", std::isnan(last_.df) ? nlohmann::json(nullptr) : nlohmann::json(last_.df)},
                    {"rg_m", last_.rg},
                    {"contact_distance_m", contact_},
                    {"rejected_candidates", last_.rejected}};
}

}  // namespace aggflow::generators
