#include "aggflow/stability.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace aggflow {

namespace {
/// r in [lo, hi] where f(r) = target, f decreasing in r (bisection).
template <class F>
double solve_decreasing(F&& f, double target, double lo, double hi) {
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (lo + hi);
    (f(m) > target ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

StabilityInput stability_input(const Scene& scene, const ParticleState& s, const std::vector<Pair>& pairs,
                               const FlowModel& flow, nlohmann::json& bonds) {
  const Physics& ph = scene.physics;
  const double rp = ph.particle_radius;
  StabilityInput in;
  in.mass = ph.particle_mass();
  in.inertia = 0.4 * in.mass * rp * rp;
  for (std::size_t i = 0; i < s.size(); ++i) {
    in.mass = std::min(in.mass, s.mass[i]);
    in.inertia = std::min(in.inertia, s.inertia[i]);
  }
  in.drag = flow.drag_coefficient(rp);
  in.rotational_drag = flow.rotational_drag_coefficient(rp);
  in.max_neighbors = 1;
  if (scene.interactions.empty() || s.size() < 2) return in;  // no pairs, no pair stiffness

  auto force = [&](double r) { return scene.normal_force(r, rp, rp); };
  auto stiffness_at = [&](double r, double h) { return std::fabs(force(r + h) - force(r - h)) / (2 * h); };
  double bond_gap = 0.0;  // surface gap below which a pair counts as a bond for the degree
  if (const auto r0 = scene.find_contact_distance(rp, rp)) {
    // Cohesive well: the stiffest point a bonded pair reaches is the wall compressed by a force equal
    // to the barrier (Fn)max.
    const double fmax = scene.max_attraction(rp, rp);
    const double rc = solve_decreasing(force, fmax, 2 * rp + 1e-7 * (*r0 - 2 * rp), *r0);
    in.normal_stiffness = stiffness_at(rc, 1e-4 * (*r0 - 2 * rp));
    bond_gap = 2.0 * (*r0 - 2 * rp);
    bonds["equilibrium_gap_m"] = *r0 - 2 * rp;
    bonds["fn_max_N"] = fmax;
  } else {
    // Purely repulsive contact (e.g. Hertz): compressed by the largest force the flow exerts on a
    // chain, the study's (Ff/p)max = 120 pi mu gamma-dot Rp^2 (docs/integrators.md).
    const double fscale = 120.0 * std::numbers::pi * ph.fluid_viscosity * ph.shear_rate * rp * rp;
    const double r_far = 2 * rp + scene.cutoff_gap(rp, rp), r_deep = 1.8 * rp;
    if (fscale > 0.0 && force(r_deep) > fscale) {
      const double rc = solve_decreasing(force, fscale, r_deep, r_far);
      in.normal_stiffness = stiffness_at(rc, 1e-6 * rp);
      bonds["compression_force_N"] = fscale;
      bonds["compressed_gap_m"] = rc - 2 * rp;
    }
    bonds["cohesive_well"] = false;
    bond_gap = scene.cutoff_gap(rp, rp);
  }
  for (const auto* m : scene.interactions) in.tangential_stiffness += m->tangential_stiffness();
  // Largest number of bonds on one particle in the initial state: the bond network's fastest mode
  // scales with it.
  std::vector<int> degree(s.size(), 0);
  for (const auto& p : pairs)
    if ((s.x[p.j] - s.x[p.i]).norm() - s.radius[p.i] - s.radius[p.j] < bond_gap) ++degree[p.i], ++degree[p.j];
  for (int d : degree) in.max_neighbors = std::max(in.max_neighbors, d);
  return in;
}

}  // namespace aggflow
