#include "aggflow/particles.hpp"

#include <cmath>
#include <numbers>

namespace aggflow {

void ParticleState::clear() {
  x.clear(); v.clear(); omega.clear(); radius.clear(); mass.clear(); inertia.clear();
}

void ParticleState::add_sphere(const Eigen::Vector3d& position, double r, double density) {
  const double m = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  x.push_back(position);
  v.push_back(Eigen::Vector3d::Zero());
  omega.push_back(Eigen::Vector3d::Zero());
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(0.4 * m * r * r);  // J = (2/5) m R^2 (docs/integrators.md)
}

Eigen::Vector3d ParticleState::centroid() const {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : x) c += p;
  return empty() ? c : Eigen::Vector3d(c / static_cast<double>(size()));
}

Eigen::Vector3d ParticleState::linear_momentum() const {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < size(); ++i) p += mass[i] * v[i];
  return p;
}

Eigen::Vector3d ParticleState::angular_momentum() const {
  Eigen::Vector3d l = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < size(); ++i) l += mass[i] * x[i].cross(v[i]) + inertia[i] * omega[i];
  return l;
}

}  // namespace aggflow
