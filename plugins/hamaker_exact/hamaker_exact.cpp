// Example plugin: the full Hamaker (1937) sphere-sphere van der Waals attraction as an
// InteractionModel, built out of tree against an installed aggflow (README.md). It uses only the
// kernel's public headers: aggflow/central_law.hpp supplies the cut-off, the overlap guard, the
// equal-radius checks, the pair loop and the derivative; the law itself lives in
// hamaker_exact_math.hpp (no aggflow dependency).

#include "hamaker_exact_math.hpp"

#include <aggflow/central_law.hpp>
#include <aggflow/plugin.hpp>
#include <aggflow/registry.hpp>

#include <algorithm>

namespace {

using namespace aggflow;

class HamakerExact final : public CentralLaw<HamakerExact> {
 public:
  static void declare(ParamDecl& d) {
    // A_H is the scene's particles.hamaker, shared with born_repulsion: not a parameter here.
    declare_cutoff_and_guard(d, 0.2, "there |F| < 1e-5 (Fn)max");
  }

  HamakerExact(const Params& p, const Scene& s)
      : CentralLaw(p, s, "hamaker_exact", "two spheres closer than the Born wall allows") {}

  /// The force on j along n_ij (positive repulsive), at the guarded gap so that an overlap does not
  /// meet the singularity at r = 2R.
  double law(double r, double R) const {
    return hamaker_exact::force(hamaker_, R, std::max(r, (2.0 + min_gap_rel_) * R));
  }
  double law_over_r(double r, double R, double /*inv_R*/) const { return law(r, R) / r; }

  void summary(nlohmann::json& j) const override {
    nlohmann::json b = common_summary();
    b["hamaker_J"] = hamaker_;
    j["hamaker_exact"] = b;
  }
};

}  // namespace

AGGFLOW_PLUGIN("hamaker_exact", "1.0")

extern "C" __attribute__((visibility("default"))) void aggflow_plugin_register(aggflow::Registries* r) {
  r->interactions.add<HamakerExact>(
      "hamaker_exact", "van der Waals attraction, full Hamaker (1937) sphere-sphere form (equal spheres)",
      "interactions.md");
}
