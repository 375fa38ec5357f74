#include "aggflow/components.hpp"
#include "aggflow/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace aggflow {

double Physics::particle_mass() const {
  return particle_density * 4.0 / 3.0 * std::numbers::pi * std::pow(particle_radius, 3);
}

double Scene::normal_force(double r, double ri, double rj) const {
  double f = 0.0;
  for (const auto* m : interactions) f += m->normal_force(r, ri, rj);
  return f;
}

double Scene::cutoff_gap(double ri, double rj) const {
  double g = 0.0;
  for (const auto* m : interactions) g = std::max(g, m->cutoff_gap(ri, rj));
  return g;
}

long long Scene::strain_interval_steps(double interval_strain) const {
  if (!(dt > 0.0)) return 1;
  const double interval_s = physics.shear_rate > 0.0 ? interval_strain / physics.shear_rate : end_time / 100.0;
  const double steps = std::round(interval_s / dt);
  if (!(steps >= 1.0)) return 1;
  return steps > 9e18 ? static_cast<long long>(9e18) : static_cast<long long>(steps);
}

namespace {
// Gaps scanned when looking for the well: log-spaced from 1e-7 of the mean radius to the cut-off.
template <class F>
double bisect(F&& f, double a, double b) {
  double fa = f(a);
  for (int it = 0; it < 200 && (b - a) > 1e-15 * (a + b); ++it) {
    double m = 0.5 * (a + b), fm = f(m);
    if ((fm > 0) == (fa > 0)) a = m, fa = fm; else b = m;
  }
  return 0.5 * (a + b);
}
}  // namespace

double Scene::contact_distance(double ri, double rj) const {
  if (interactions.empty()) return ri + rj;
  if (auto r = find_contact_distance(ri, rj)) return *r;
  const double rsum = ri + rj;
  throw ConfigError("<interactions>", fmt::format(
      "the configured interactions have no equilibrium separation (no zero crossing of the normal force from "
      "repulsive to attractive at surface gaps between {:g} m and {:g} m); a cohesive potential needs a repulsive "
      "wall, e.g. born_repulsion", 1e-7 * 0.5 * rsum, std::max(cutoff_gap(ri, rj), 1e-3 * rsum)));
}

std::optional<double> Scene::find_contact_distance(double ri, double rj) const {
  const double rsum = ri + rj;
  if (interactions.empty()) return std::nullopt;
  const double gmax = std::max(cutoff_gap(ri, rj), 1e-3 * rsum);
  const double gmin = 1e-7 * 0.5 * rsum;
  const int n = 4000;
  auto force_at_gap = [&](double g) { return normal_force(rsum + g, ri, rj); };
  double g_prev = gmin, f_prev = force_at_gap(gmin);
  for (int k = 1; k <= n; ++k) {
    double g = gmin * std::pow(gmax / gmin, double(k) / n);
    double f = force_at_gap(g);
    if (f_prev > 0.0 && f <= 0.0) return rsum + bisect(force_at_gap, g_prev, g);
    g_prev = g, f_prev = f;
  }
  return std::nullopt;
}

double Scene::max_attraction(double ri, double rj) const {
  const auto r0 = find_contact_distance(ri, rj);
  if (!r0) return 0.0;
  const double rsum = ri + rj;
  const double g0 = *r0 - rsum;
  const double gmax = std::max(cutoff_gap(ri, rj), 2.0 * g0);
  const int n = 4000;
  double best = 0.0, best_g = g0;
  for (int k = 0; k <= n; ++k) {
    double g = g0 * std::pow(gmax / g0, double(k) / n);
    double a = -normal_force(rsum + g, ri, rj);
    if (a > best) best = a, best_g = g;
  }
  // Golden-section refinement around the best sample.
  double a = best_g * std::pow(gmax / g0, -1.0 / n), b = best_g * std::pow(gmax / g0, 1.0 / n);
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  auto attr = [&](double g) { return -normal_force(rsum + g, ri, rj); };
  for (int it = 0; it < 100; ++it) {
    double c = b - phi * (b - a), d = a + phi * (b - a);
    if (attr(c) > attr(d)) b = d; else a = c;
  }
  return std::max(best, attr(0.5 * (a + b)));
}

}  // namespace aggflow
