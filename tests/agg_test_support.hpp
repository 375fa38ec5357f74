#pragma once
// Helpers of the component tests (test_morphology, test_generators, test_h5md, the lbm and ibm
// tests): Params from a declaration's defaults, and a stand-in for the default cohesive interactions (docs/interactions.md,
// van der Waals near-contact + Born) so that generator tests do not depend on modules/interactions.

#include "aggflow/components.hpp"
#include "aggflow/params.hpp"
#include "temp_dir.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace aggtest {

/// Params with every default of `decl`, then `given` applied as if written in a config; every given
/// key must be declared and in range (a test that sets a mistyped key fails here, not silently).
inline aggflow::Params make_params(const aggflow::ParamDecl& decl,
                                   const std::vector<std::pair<std::string, aggflow::ParamValue>>& given = {},
                                   const std::string& block = "test") {
  aggflow::Params p;
  p.block = block;
  for (const auto& s : decl.specs())
    if (s.default_value) p.set(s.name, *s.default_value, aggflow::ValueOrigin::Default);
  for (const auto& [k, v] : given) {
    INFO("parameter " << k);
    REQUIRE(decl.find(k) != nullptr);
    REQUIRE(aggflow::check_range(*decl.find(k), v).empty());
    p.set(k, v, aggflow::ValueOrigin::Config, aggflow::SourceMark{"test.yaml", 1, 1});
  }
  return p;
}

/// Normal force of docs/interactions.md: vdW -A/(12(s-2)) plus Born (Feke et al. 1984), F = -(1/Rp) dV/ds
/// (positive: repulsive), for equal spheres of radius Rp. Defaults: the study's reference
/// constants, whose equilibrium gap is 0.482 nm (computed, docs/interactions.md).
class VdwBornModel : public aggflow::InteractionModel {
 public:
  explicit VdwBornModel(double a_h = 5.92e-21, double n_born = 1.0e-23) : a_(a_h), nb_(n_born) {}
  double cutoff_gap(double ri, double) const override { return 0.5 * ri; }
  double normal_force(double r, double ri, double) const override {
    const double rp = ri, s = r / rp;
    const double dvdw = a_ / (12.0 * (s - 2.0) * (s - 2.0));  // dV_vdW/ds
    const double b = (s * s - 14 * s + 54) / std::pow(s - 2, 7) + (60 - 2 * s * s) / std::pow(s, 7) +
                     (s * s + 14 * s + 54) / std::pow(s + 2, 7);
    const double db = (2 * s - 14) / std::pow(s - 2, 7) - 7 * (s * s - 14 * s + 54) / std::pow(s - 2, 8) +
                      (-4 * s) / std::pow(s, 7) - 7 * (60 - 2 * s * s) / std::pow(s, 8) + (2 * s + 14) / std::pow(s + 2, 7) -
                      7 * (s * s + 14 * s + 54) / std::pow(s + 2, 8);
    const double dborn = a_ * nb_ * (db / s - b / (s * s));  // dV_Born/ds
    return -(dvdw + dborn) / rp;
  }
  void add_forces(const aggflow::ParticleState&, const aggflow::PairView&, aggflow::ForceAccumulator&,
                  const aggflow::Clock&) const override {}

 private:
  double a_, nb_;
};

/// A linear spring with its zero crossing at a known surface gap (repulsive inside, attractive out).
class GapSpring : public aggflow::InteractionModel {
 public:
  explicit GapSpring(double gap) : gap_(gap) {}
  double cutoff_gap(double, double) const override { return 20.0 * gap_; }
  double normal_force(double r, double ri, double rj) const override { return -(r - ri - rj - gap_); }
  void add_forces(const aggflow::ParticleState&, const aggflow::PairView&, aggflow::ForceAccumulator&,
                  const aggflow::Clock&) const override {}

 private:
  double gap_;
};

/// A scene with default physics and the given interaction attached.
inline aggflow::Scene make_scene(aggflow::InteractionModel& m) {
  aggflow::Scene s;
  s.interactions.push_back(&m);
  s.dt = 1e-9;
  return s;
}

inline std::filesystem::path temp_dir(const std::string& name) { return aggflow::test::unique_temp_dir(name); }

}  // namespace aggtest
