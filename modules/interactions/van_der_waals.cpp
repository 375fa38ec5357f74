#include "modules/interactions/van_der_waals.hpp"

#include "aggflow/pair_kernel.hpp"

#include <spdlog/spdlog.h>

namespace aggflow::modules {

void VanDerWaals::declare(ParamDecl& d) {
  // A_H is a scene constant (particles.hamaker), shared with born_repulsion: not declared here.
  declare_cutoff_and_guard(d, 0.2, "there |F| = 1.2e-5 (Fn)max");
}

VanDerWaals::VanDerWaals(const Params& p, const Scene& s)
    : CentralLaw(p, s, "van_der_waals", "two spheres nearly touch: the Born wall should have kept them apart") {}

void VanDerWaals::summary(nlohmann::json& j) const {
  nlohmann::json m = common_summary();
  m["hamaker_J"] = hamaker_;
  j["van_der_waals"] = m;
}

}  // namespace aggflow::modules
