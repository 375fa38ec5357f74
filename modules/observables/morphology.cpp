// Morphology math. Equations: docs/aggregates.md (numbered there).
#include "modules/observables/morphology.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace aggflow::morphology {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

double radius_of_gyration(const std::vector<Eigen::Vector3d>& x) {
  // docs/aggregates.md eq. (1): Rg^2 = (1/N) sum |x_i - x_c|^2 (two passes: no cancellation).
  if (x.size() < 2) return 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : x) c += p;
  c /= static_cast<double>(x.size());
  double s = 0.0;
  for (const auto& p : x) s += (p - c).squaredNorm();
  return std::sqrt(s / static_cast<double>(x.size()));
}

double structure_factor(double df) {
  // Gmachowski (2002), docs/aggregates.md eq. (2).
  if (!(df > 0.0)) return kNaN;
  const double a = 1.728 - 0.5 * df;
  const double d = 1.56 - a * a;
  if (d < 0.0) return kNaN;
  const double base = std::sqrt(d) - 0.228;
  if (!(base > 0.0)) return kNaN;
  return std::pow(base, df) * std::pow((2.0 + df) / df, 0.5 * df);
}

double DfSolution::value_or_nan() const { return ok() ? df : kNaN; }

double rg_over_rp(double n, double df) {
  // eq. (1) solved for Rg: Rg/Rp = (N / S(Df))^(1/Df).
  const double s = structure_factor(df);
  if (!(s > 0.0) || !(n > 0.0)) return kNaN;
  return std::pow(n / s, 1.0 / df);
}

DfSolution solve_fractal_dimension(double n, double rg_rp, double lo, double hi) {
  DfSolution out;
  if (!std::isfinite(n) || !std::isfinite(rg_rp) || n < 2.0 || !(rg_rp > 0.0) || !(lo < hi) ||
      !(structure_factor(lo) > 0.0) || !(structure_factor(hi) > 0.0)) {
    out.status = DfSolution::Status::Invalid;
    out.df = kNaN;
    out.message = fmt::format(
        "no fractal dimension for N = {}, Rg/Rp = {:.6g} on [{}, {}]: needs N >= 2, Rg > 0 and S(Df) > 0 on the bracket",
        n, rg_rp, lo, hi);
    return out;
  }
  // Residual in log form (docs/aggregates.md eq. (3)).
  const double ln_n = std::log(n), ln_rg = std::log(rg_rp);
  auto g = [&](double df) { return std::log(structure_factor(df)) + df * ln_rg - ln_n; };
  double a = lo, b = hi, fa = g(a), fb = g(b);
  if (fa == 0.0) { out.status = DfSolution::Status::Root; out.df = a; return out; }
  if (fb == 0.0) { out.status = DfSolution::Status::Root; out.df = b; return out; }
  if (fa > 0.0 && fb > 0.0) {
    out.status = DfSolution::Status::TooSparse;
    out.df = lo;
    out.message = fmt::format(
        "no fractal dimension in [{}, {}] for N = {}, Rg/Rp = {:.6g}: S({})(Rg/Rp)^{} = {:.6g} already exceeds N "
        "(more open than Df = {})", lo, hi, n, rg_rp, lo, lo, std::exp(fa + ln_n), lo);
    return out;
  }
  if (fa < 0.0 && fb < 0.0) {
    out.status = DfSolution::Status::TooCompact;
    out.df = hi;
    out.message = fmt::format(
        "no fractal dimension in [{}, {}] for N = {}, Rg/Rp = {:.6g}: S({})(Rg/Rp)^{} = {:.6g} is still below N "
        "(denser than Df = {})", lo, hi, n, rg_rp, hi, hi, std::exp(fb + ln_n), hi);
    return out;
  }
  // Brent's method (Brent 1973, "Algorithms for minimization without derivatives", ch. 4).
  double c = a, fc = fa, d = b - a, e = d;
  const double tol_abs = 1e-13;
  int it = 0;
  for (; it < 200; ++it) {
    if ((fb > 0.0) == (fc > 0.0)) { c = a; fc = fa; d = e = b - a; }
    if (std::abs(fc) < std::abs(fb)) { a = b; b = c; c = a; fa = fb; fb = fc; fc = fa; }
    const double tol = 2.0 * std::numeric_limits<double>::epsilon() * std::abs(b) + 0.5 * tol_abs;
    const double m = 0.5 * (c - b);
    if (std::abs(m) <= tol || fb == 0.0) break;
    if (std::abs(e) >= tol && std::abs(fa) > std::abs(fb)) {
      double p, q, r;
      const double s = fb / fa;
      if (a == c) {  // secant
        p = 2.0 * m * s;
        q = 1.0 - s;
      } else {  // inverse quadratic interpolation
        q = fa / fc;
        r = fb / fc;
        p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0));
        q = (q - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0) q = -q; else p = -p;
      if (2.0 * p < std::min(3.0 * m * q - std::abs(tol * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = m;
        e = m;
      }
    } else {
      d = m;
      e = m;
    }
    a = b;
    fa = fb;
    b += (std::abs(d) > tol) ? d : (m > 0.0 ? tol : -tol);
    fb = g(b);
  }
  out.status = DfSolution::Status::Root;
  out.df = b;
  out.iterations = it;
  return out;
}

double fractal_dimension(const std::vector<Eigen::Vector3d>& x, double rp) {
  return solve_fractal_dimension(static_cast<double>(x.size()), radius_of_gyration(x) / rp).value_or_nan();
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> bonds(const std::vector<Eigen::Vector3d>& x,
                                                           const std::vector<double>& r, double bond_gap) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  const std::size_t n = x.size();
  if (n < 2) return out;
  auto test = [&](std::size_t i, std::size_t j) {
    const double gap = (x[j] - x[i]).norm() - r[i] - r[j];
    if (gap < bond_gap) out.emplace_back(static_cast<std::uint32_t>(std::min(i, j)), static_cast<std::uint32_t>(std::max(i, j)));
  };
  if (n <= 256) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) test(i, j);
    return out;
  }
  // Cell list: cell edge = largest bonding centre distance.
  const double rmax = *std::max_element(r.begin(), r.end());
  const double h = 2.0 * rmax + std::max(bond_gap, 0.0);
  Eigen::Vector3d lo = x[0];
  for (const auto& p : x) lo = lo.cwiseMin(p);
  auto key = [](long long a, long long b, long long c) {
    return (static_cast<unsigned long long>(a & 0x1fffff) << 42) | (static_cast<unsigned long long>(b & 0x1fffff) << 21) |
           static_cast<unsigned long long>(c & 0x1fffff);
  };
  std::unordered_map<unsigned long long, std::vector<std::uint32_t>> cells;
  std::vector<Eigen::Array3i> idx(n);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d q = (x[i] - lo) / h;
    idx[i] = Eigen::Array3i(int(std::floor(q.x())), int(std::floor(q.y())), int(std::floor(q.z())));
    cells[key(idx[i].x(), idx[i].y(), idx[i].z())].push_back(static_cast<std::uint32_t>(i));
  }
  for (std::size_t i = 0; i < n; ++i)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells.find(key(idx[i].x() + dx, idx[i].y() + dy, idx[i].z() + dz));
          if (it == cells.end()) continue;
          for (auto j : it->second)
            if (j > i) test(i, j);
        }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int> clusters(std::size_t n, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& b, int* n_clusters) {
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];  // path halving
      i = parent[i];
    }
    return i;
  };
  for (const auto& [i, j] : b) {
    auto ri = find(i), rj = find(j);
    if (ri != rj) parent[std::max(ri, rj)] = std::min(ri, rj);
  }
  std::vector<int> label(n, -1), root_label(n, -1);
  int k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    auto root = find(static_cast<std::uint32_t>(i));
    if (root_label[root] < 0) root_label[root] = k++;
    label[i] = root_label[root];
  }
  if (n_clusters) *n_clusters = k;
  return label;
}

int count_clusters(const std::vector<Eigen::Vector3d>& x, const std::vector<double>& r, double bond_gap) {
  int k = 0;
  clusters(x.size(), bonds(x, r, bond_gap), &k);
  return k;
}

double window_average(const std::vector<double>& t, const std::vector<double>& y, double window) {
  // docs/aggregates.md eq. (4): <y> = (1/T) int_{t_end-T}^{t_end} y dt, trapezoidal.
  const std::size_t n = t.size();
  if (n < 2 || y.size() != n || !(window > 0.0)) return kNaN;
  const double t_end = t.back(), t0 = t_end - window;
  if (t.front() > t0 + 1e-12 * window) return kNaN;  // shorter than the window
  double integral = 0.0;
  for (std::size_t k = n - 1; k > 0; --k) {
    double ta = t[k - 1], tb = t[k], ya = y[k - 1], yb = y[k];
    if (tb <= t0) break;
    if (ta < t0) {  // interpolate at the window start
      const double w = (t0 - ta) / (tb - ta);
      ya = ya + w * (yb - ya);
      ta = t0;
    }
    integral += 0.5 * (ya + yb) * (tb - ta);
  }
  return integral / window;
}

}  // namespace aggflow::morphology
