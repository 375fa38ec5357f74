#pragma once
// The inputs of an integrator's stability bound, from the built scene (docs/integrators.md,
// "Stability bound"): the stiffest normal bond a pair reaches, the tangential stiffness, the drag
// and the largest number of bonds on one particle.

#include "aggflow/components.hpp"

#include <vector>

namespace aggflow {

/// Characterise the pair laws at the scene's particle radius. `bonds` receives what was found
/// (equilibrium_gap_m and fn_max_N for a cohesive well; the compression used otherwise).
StabilityInput stability_input(const Scene& scene, const ParticleState& s, const std::vector<Pair>& pairs,
                               const FlowModel& flow, nlohmann::json& bonds);

}  // namespace aggflow
