#include "modules/builtin.hpp"
#include "modules/interactions/born_repulsion.hpp"
#include "modules/interactions/hertz_contact.hpp"
#include "modules/interactions/tangential_spring.hpp"
#include "modules/interactions/van_der_waals.hpp"

namespace aggflow::modules {

void register_interactions(Registries& r) {
  r.interactions.add<VanDerWaals>("van_der_waals",
                                  "van der Waals attraction, near-contact Hamaker form -A_H/(12(s-2)) (equal spheres)",
                                  "interactions.md");
  r.interactions.add<BornRepulsion>("born_repulsion", "Born repulsion of two equal spheres (Feke et al. 1984)",
                                    "interactions.md");
  r.interactions.add<TangentialSpring>(
      "tangential_spring",
      "restoring sliding and bending springs between bonded particles, capped at k_t d_max (Becker & Briesen 2008)",
      "interactions.md");
  r.interactions.add<HertzContact>("hertz_contact",
                                   "Hertz elastic contact of two equal spheres, repulsive while they overlap (no cohesive well)",
                                   "interactions.md");
}

}  // namespace aggflow::modules
