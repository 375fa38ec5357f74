#include "modules/flow/lbm/validation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace aggflow::lbm {

double couette_error(const LatticeSolver& s, double U, int skip) {
  const Grid& g = s.grid();
  double e = 0;
  s.for_each_node([&](int, int, int z, std::size_t c) {
    if (z < skip || z >= g.nz - skip) return;
    double rho;
    std::array<double, 3> u;
    s.node(c, rho, u);
    double ex = 2.0 * U * z_centre(z, g.nz) / g.nz;
    e = std::max({e, std::abs(u[0] - ex), std::abs(u[1]), std::abs(u[2])});
  });
  s.comm().max(&e, 1);
  return e / std::abs(U);
}

double poiseuille_exact(int k, int nz, double g, double nu) {
  double zeta = k + 0.5;
  return g / (2.0 * nu) * zeta * (nz - zeta);
}

double poiseuille_error(const LatticeSolver& s, double gx, double nu) {
  const Grid& g = s.grid();
  double e = 0, umax = g.nz * g.nz * gx / (8.0 * nu);
  s.for_each_node([&](int, int, int z, std::size_t c) {
    double rho;
    std::array<double, 3> u;
    s.node(c, rho, u);
    e = std::max({e, std::abs(u[0] - poiseuille_exact(z, g.nz, gx, nu)), std::abs(u[1]), std::abs(u[2])});
  });
  s.comm().max(&e, 1);
  return e / umax;
}

NodeState taylor_green_state(int x, int y, int nx, int ny, double U0, double nu) {
  const double kx = 2 * std::numbers::pi / nx, ky = 2 * std::numbers::pi / ny;
  NodeState s;
  const double sx = std::sin(kx * x), cx = std::cos(kx * x), sy = std::sin(ky * y), cy = std::cos(ky * y);
  s.u = {U0 * sx * cy, -U0 * cx * sy * kx / ky, 0.0};
  // pressure p = -rho U0^2/4 (cos 2kx + cos 2ky) (for kx = ky); rho = 1 + p / c_s^2
  s.rho = 1.0 - 0.75 * U0 * U0 * (std::cos(2 * kx * x) + std::cos(2 * ky * y));
  s.grad = {U0 * kx * cx * cy, -U0 * ky * sx * sy, 0, U0 * kx * sx * sy * kx / ky, -U0 * cx * cy * kx, 0, 0, 0, 0};
  (void)nu;
  return s;
}

double rms_velocity(const LatticeSolver& s) {
  double sum = 0;
  s.for_each_node([&](int, int, int, std::size_t c) {
    double rho;
    std::array<double, 3> u;
    s.node(c, rho, u);
    sum += u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
  });
  s.comm().sum(&sum, 1);
  return std::sqrt(sum / static_cast<double>(s.grid().cells()));
}

void DecayFit::add(double t, double a) {
  t_.push_back(t);
  l_.push_back(std::log(a));
}

std::vector<double> DecayFit::samples() const {
  std::vector<double> v;
  for (std::size_t k = 0; k < t_.size(); ++k) v.push_back(t_[k]), v.push_back(l_[k]);
  return v;
}

void DecayFit::set_samples(const std::vector<double>& v) {
  if (v.size() % 2 != 0) throw CheckpointError("checkpoint: the Taylor-Green fit samples are incomplete");
  t_.clear();
  l_.clear();
  for (std::size_t k = 0; k < v.size(); k += 2) t_.push_back(v[k]), l_.push_back(v[k + 1]);
}

double DecayFit::rate() const {
  const double n = static_cast<double>(t_.size());
  double st = 0, sl = 0, stt = 0, stl = 0;
  for (std::size_t i = 0; i < t_.size(); ++i) {
    st += t_[i];
    sl += l_[i];
    stt += t_[i] * t_[i];
    stl += t_[i] * l_[i];
  }
  return -(n * stl - st * sl) / (n * stt - st * st);
}

nlohmann::json validation_block(const std::string& name, const std::string& quantity, double value, double reference,
                                double error, double tolerance) {
  return {{"name", name},   {"quantity", quantity}, {"value", value},
          {"reference", reference}, {"error", error}, {"tolerance", tolerance}, {"passed", error <= tolerance}};
}

}  // namespace aggflow::lbm
