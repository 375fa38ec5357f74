#include "modules/interactions/born_repulsion.hpp"

#include "aggflow/pair_kernel.hpp"

#include <spdlog/spdlog.h>

namespace aggflow::modules {

void BornRepulsion::declare(ParamDecl& d) {
  d.real("n_born", 1.0e-23, "1",
         "Born constant N_Born of Feke et al. (1984); (sigma/Rp)^6/37800 with sigma the collision diameter")
      .positive();
  declare_cutoff_and_guard(d, 0.01, "there |F| < 1e-10 (Fn)max");
}

BornRepulsion::BornRepulsion(const Params& p, const Scene& s)
    : CentralLaw(p, s, "born_repulsion", "the Born wall was crossed: is the time step too large for its stiffness?"),
      n_born_(p.real("n_born")) {}

void BornRepulsion::summary(nlohmann::json& j) const {
  nlohmann::json m = common_summary();
  m["n_born"] = n_born_;
  j["born_repulsion"] = m;
}

}  // namespace aggflow::modules
