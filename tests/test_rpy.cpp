// The Rotne-Prager-Yamakawa flow (docs/flow.md, "rpy"): the mobility tensor against the exact
// two-sphere results it must reproduce, its symmetry and positive definiteness, the far-field
// disturbance of the shear against Batchelor & Green (1972), and motions through the overdamped
// integrator (rigid doublet against the rigid-body solution of the same mobility; the free sphere is
// in test_overdamped.cpp, run with both mobilities).
#include "modules/flow/rpy/rpy_flow.hpp"
#include "modules/flow/rpy/rpy_tensor.hpp"
#include "modules/generators/generators.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>
#include <Eigen/Dense>

#include <cmath>
#include <numbers>
#include <random>

using namespace aggflow;
using namespace aggflow::modules;

namespace {
// Dimensionless units (a = mu = 1): the mobility is then O(1) in every block.
constexpr double kA = 1.0, kMu = 1.0;

/// Smallest eigenvalue of the grand mobility, rotational rows and columns scaled by a so that all
/// blocks have the units of 1/(mu a), over 6 pi mu a.
double min_eigenvalue(const std::vector<Eigen::Vector3d>& x, double a) {
  Eigen::MatrixXd M = rpy::grand_mobility(x, a, 1e-3);
  Eigen::VectorXd d(M.rows());
  for (Eigen::Index i = 0; i < M.rows(); ++i) d[i] = i % 6 < 3 ? 1.0 : a;
  M = (6 * std::numbers::pi * 1e-3 * a) * d.asDiagonal() * M * d.asDiagonal();
  REQUIRE((M - M.transpose()).norm() <= 1e-14 * M.norm());
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff();
}

Eigen::Vector3d settle(double rho, const Eigen::Vector3d& line, const Eigen::Vector3d& f) {
  std::vector<Eigen::Vector3d> x = {Eigen::Vector3d::Zero(), rho * kA * line}, F(2, f), T(2, Eigen::Vector3d::Zero()),
                               U(2, Eigen::Vector3d::Zero()), W(2, Eigen::Vector3d::Zero());
  rpy::apply_mobility(x, kA, kMu, F, T, U, W);
  return 0.5 * (U[0] + U[1]) * 6 * std::numbers::pi * kMu * kA;
}
}  // namespace

TEST_CASE("rpy: two spheres settle as the exact two-sphere mobility to O(rho^-3)", "[rpy]") {
  // Batchelor (1976): x11 + x12 = 1 + 3/(2 rho) - 1/rho^3 - 15/(4 rho^4) + O(rho^-6), y11 + y12 =
  // 1 + 3/(4 rho) + 1/(2 rho^3) - 17/(16 rho^6) + O(rho^-8). RPY is exact in the pair terms and has no
  // self-correction: the difference is exactly the first self term.
  const Eigen::Vector3d ez(0, 0, 1), ex(1, 0, 0);
  for (double rho : {2.0, 2.5, 4.0, 8.0}) {
    const double along = -settle(rho, ez, -ez).z(), across = -settle(rho, ex, -ez).z();
    INFO("rho " << rho);
    CHECK(along == Approx(1 + 1.5 / rho - std::pow(rho, -3)).epsilon(1e-13));
    CHECK(across == Approx(1 + 0.75 / rho + 0.5 * std::pow(rho, -3)).epsilon(1e-13));
    // against the exact functions at that order: the error is the omitted self-term
    const double ex_along = 1 + 1.5 / rho - std::pow(rho, -3) - 3.75 * std::pow(rho, -4);
    const double ex_across = 1 + 0.75 / rho + 0.5 * std::pow(rho, -3) - (17.0 / 16.0) * std::pow(rho, -6);
    CHECK(std::abs(along / ex_along - 1) == Approx(3.75 * std::pow(rho, -4) / ex_along).epsilon(1e-9));
    CHECK(std::abs(across / ex_across - 1) < 1.1 * (17.0 / 16.0) * std::pow(rho, -6) / ex_across);
  }
  // no sideways drift or spin when settling along the line of centres
  std::vector<Eigen::Vector3d> x = {Eigen::Vector3d::Zero(), 3.0 * ez}, F(2, -ez), T(2, Eigen::Vector3d::Zero()),
                               U(2, Eigen::Vector3d::Zero()), W(2, Eigen::Vector3d::Zero());
  rpy::apply_mobility(x, kA, kMu, F, T, U, W);
  CHECK(U[0].head<2>().norm() < 1e-15);
  CHECK(W[0].norm() < 1e-15);
}

TEST_CASE("rpy: the blocks are continuous at contact and vanish for coincident spheres", "[rpy]") {
  const Eigen::Vector3d e = Eigen::Vector3d(1, 2, -0.5).normalized();
  const auto in = rpy::pair_blocks((2 - 1e-10) * e, kA, kMu), out = rpy::pair_blocks((2 + 1e-10) * e, kA, kMu);
  CHECK(in.tt_iso == Approx(out.tt_iso).epsilon(1e-9));
  CHECK(in.tt_nn == Approx(out.tt_nn).epsilon(1e-9));
  CHECK(in.rr_iso == Approx(out.rr_iso).epsilon(1e-9));
  CHECK(in.rr_nn == Approx(out.rr_nn).epsilon(1e-9));
  CHECK(in.c == Approx(out.c).epsilon(1e-9));
  // Wajnryb et al. (2013): coincident spheres move as one (tt = self, no coupling)
  const auto z = rpy::pair_blocks(Eigen::Vector3d::Zero(), kA, kMu);
  CHECK(z.tt_iso == Approx(1 / (6 * std::numbers::pi)).epsilon(1e-14));
  CHECK(z.tt_nn == 0.0);
  CHECK(z.c == 0.0);
  CHECK(z.rr_iso == Approx(1 / (8 * std::numbers::pi)).epsilon(1e-14));
}

TEST_CASE("rpy: the grand mobility is symmetric positive definite", "[rpy]") {
  const double a = 1e-6;
  std::mt19937 g(11);
  SECTION("random clouds, overlapping to dilute") {
    for (double box : {0.3e-6, 1e-6, 3e-6, 10e-6}) {
      std::uniform_real_distribution<double> u(-box, box);
      std::vector<Eigen::Vector3d> x;
      for (int i = 0; i < 40; ++i) x.push_back({u(g), u(g), u(g)});
      INFO("box " << box);
      CHECK(min_eigenvalue(x, a) > 1e-3);
    }
  }
  SECTION("touching and overlapping pairs") {
    const Eigen::Vector3d e = Eigen::Vector3d(0.3, -0.4, 0.866).normalized();
    for (double rho : {0.05, 0.5, 1.0, 1.9, 2.0, 2.00048, 2.1, 3.0}) {
      INFO("rho " << rho);
      CHECK(min_eigenvalue({Eigen::Vector3d::Zero(), e * rho * a}, a) > 1e-3);
    }
    // coincident spheres move as one: semi-definite, not definite
    CHECK(min_eigenvalue({Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, a) > -1e-12);
  }
  SECTION("the ten reference aggregates") {
    for (int k = 1; k <= 10; ++k) {
      auto sim = test::make_sim(R"(
study: {aggregate: 1, ffp_max_N: 1.0e-9, fn_ratio: 10, ft_ratio: 1}
aggregate: {type: tunable_fractal}
interactions:
  - {type: van_der_waals}
  - {type: born_repulsion}
  - {type: tangential_spring}
observables: []
outputs: []
flow: {type: rpy}
integrator: {type: overdamped}
run: {duration_strain: 0, checkpoint_interval_strain: 0}
)",
                                "rpy-spd", {"study.aggregate=" + std::to_string(k)});
      INFO("aggregate " << k);
      REQUIRE(sim->state().size() == 50);
      CHECK(min_eigenvalue(sim->state().x, sim->state().radius[0]) > 1e-3);
    }
  }
}

TEST_CASE("rpy: the grand mobility of 400-sphere aggregates is symmetric positive definite", "[rpy]") {
  // Large N: a dense and a loose tunable_fractal aggregate at contact (the blocks at r = 2a + gap),
  // each with one pair pushed into overlap. Cholesky succeeds only on a positive definite matrix.
  for (double df : {1.9, 2.3}) {
    generators::FractalOptions o;
    o.n = 400, o.df_target = df;
    auto agg = generators::tunable_fractal(o, 1.0, 2.0005);
    agg.x[1] = agg.x[0] + 0.7 * (agg.x[1] - agg.x[0]);
    Eigen::MatrixXd M = rpy::grand_mobility(agg.x, 1.0, 1.0);
    INFO("Df " << df);
    CHECK((M - M.transpose()).norm() <= 1e-14 * M.norm());
    Eigen::LLT<Eigen::MatrixXd> llt(M);
    CHECK(llt.info() == Eigen::Success);
  }
}

TEST_CASE("rpy: applying the mobility row by row equals the assembled matrix, on every vector level and thread count",
          "[rpy]") {
  // The cloud spans 8 radii, so some pairs overlap (the general path) and most do not (the vector
  // loop); every vector level this CPU has, on 1 and 2 threads; the result must not depend on the
  // threads at all.
  const std::size_t n = GENERATE(as<std::size_t>{}, 25, 300);
  std::mt19937 g(5);
  const double box = 4.0 * std::cbrt(static_cast<double>(n) / 25.0);
  std::uniform_real_distribution<double> u(-box, box);
  std::vector<Eigen::Vector3d> x(n), F(n), T(n);
  Eigen::VectorXd f(6 * n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = {u(g), u(g), u(g)}, F[i] = {u(g), u(g), u(g)}, T[i] = {u(g), u(g), u(g)};
    f.segment<3>(6 * i) = F[i], f.segment<3>(6 * i + 3) = T[i];
  }
  if (n == 25) x[7] = x[3];  // coincident spheres move as one
  const Eigen::VectorXd v = rpy::grand_mobility(x, kA, kMu) * f;
  Eigen::Matrix3d E;
  E << 0.1, 0.2, 0.5, 0.2, -0.3, 0.0, 0.5, 0.0, 0.2;
  int overlapping = 0;
  std::vector<Eigen::Vector3d> su(n, Eigen::Vector3d::Zero()), sw(n, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d du, dw;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      overlapping += (x[i] - x[j]).norm() < 2 * kA;
      rpy::strain_disturbance(x[i] - x[j], kA, E, du, dw);
      su[i] += du, sw[i] += dw;
    }
  }
  CHECK(overlapping > 0);
  CHECK(overlapping < static_cast<int>(n * (n - 1) / 4));
  const int top = static_cast<int>(rpy::default_simd_level());
  for (int level = 0; level <= top; ++level) {
    std::vector<Eigen::Vector3d> one_thread;
    for (int threads : {1, 2}) {
      INFO("n " << n << ", level " << simd::name(static_cast<simd::Level>(level)) << ", threads " << threads);
      rpy::ProductOptions opt;
      opt.level = static_cast<simd::Level>(level), opt.threads = threads, opt.threads_from = 0;
      std::vector<Eigen::Vector3d> U(n, Eigen::Vector3d::Zero()), W(n, Eigen::Vector3d::Zero());
      rpy::apply_mobility(x, kA, kMu, F, T, U, W, nullptr, opt);
      for (std::size_t i = 0; i < n; ++i) {
        CHECK((v.segment<3>(6 * i) - U[i]).norm() <= 1e-13 * v.segment<3>(6 * i).norm());
        CHECK((v.segment<3>(6 * i + 3) - W[i]).norm() <= 1e-13 * v.segment<3>(6 * i + 3).norm());
      }
      // with the strain: the disturbance of every pair, overlapping ones included
      std::vector<Eigen::Vector3d> UE(n, Eigen::Vector3d::Zero()), WE(n, Eigen::Vector3d::Zero());
      rpy::apply_mobility(x, kA, kMu, F, T, UE, WE, &E, opt);
      for (std::size_t i = 0; i < n; ++i) {
        CHECK((UE[i] - U[i] - su[i]).norm() <= 1e-12 * U[i].norm());
        CHECK((WE[i] - W[i] - sw[i]).norm() <= 1e-12 * W[i].norm());
      }
      if (threads == 1) one_thread = UE;
      else
        for (std::size_t i = 0; i < n; ++i) REQUIRE(UE[i] == one_thread[i]);
    }
  }
}

TEST_CASE("rpy: the vector product equals the assembled matrix on the ten reference aggregates", "[rpy]") {
  // at contact (r = 2a + the bond gap), the configuration every run of the study starts from
  std::mt19937 g(3);
  std::normal_distribution<double> nd;
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  E(0, 2) = E(2, 0) = 0.5;
  for (int k = 1; k <= 10; ++k) {
    generators::FractalOptions o;
    o.seed = generators::kReferenceSeeds[static_cast<std::size_t>(k - 1)];
    const auto agg = generators::tunable_fractal(o, 1.0, generators::kReferenceContactOverRp);
    const std::size_t n = agg.x.size();
    std::vector<Eigen::Vector3d> F(n), T(n);
    Eigen::VectorXd f(6 * n);
    for (std::size_t i = 0; i < n; ++i) {
      F[i] = {nd(g), nd(g), nd(g)}, T[i] = {nd(g), nd(g), nd(g)};
      f.segment<3>(6 * i) = F[i], f.segment<3>(6 * i + 3) = T[i];
    }
    const Eigen::VectorXd v = rpy::grand_mobility(agg.x, kA, kMu) * f;
    std::vector<Eigen::Vector3d> U(n, Eigen::Vector3d::Zero()), W(n, Eigen::Vector3d::Zero());
    rpy::apply_mobility(agg.x, kA, kMu, F, T, U, W);
    std::vector<Eigen::Vector3d> UE(n, Eigen::Vector3d::Zero()), WE(n, Eigen::Vector3d::Zero());
    rpy::apply_mobility(agg.x, kA, kMu, F, T, UE, WE, &E);
    double worst = 0.0, worst_e = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      worst = std::max({worst, (v.segment<3>(6 * i) - U[i]).norm() / v.segment<3>(6 * i).norm(),
                        (v.segment<3>(6 * i + 3) - W[i]).norm() / v.segment<3>(6 * i + 3).norm()});
      Eigen::Vector3d su = Eigen::Vector3d::Zero(), sw = Eigen::Vector3d::Zero(), du, dw;
      for (std::size_t j = 0; j < n; ++j) {
        if (j == i) continue;
        rpy::strain_disturbance(agg.x[i] - agg.x[j], kA, E, du, dw);
        su += du, sw += dw;
      }
      worst_e = std::max({worst_e, (UE[i] - U[i] - su).norm() / U[i].norm(), (WE[i] - W[i] - sw).norm() / W[i].norm()});
    }
    INFO("aggregate " << k);
    CHECK(worst <= 1e-13);
    CHECK(worst_e <= 1e-12);
  }
}

TEST_CASE("rpy: the shear disturbance gives Batchelor & Green's relative velocity to O(rho^-5)", "[rpy]") {
  // Two force-free spheres in the strain E move apart at V = E.r - [A n n + B (I - n n)].E.r with
  // A = 5/rho^3 - 8/rho^5 + O(rho^-6), B = 16/(3 rho^5) + O(rho^-6) (Batchelor & Green 1972): the
  // first reflection is exact to O(rho^-5).
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  E(0, 2) = E(2, 0) = 0.5;
  for (double rho : {2.5, 4.0, 10.0}) {
    Eigen::Vector3d du_i, dw_i, du_j, dw_j;
    const Eigen::Vector3d n = Eigen::Vector3d(1, 0, 1).normalized(), r = rho * kA * n;
    rpy::strain_disturbance(r, kA, E, du_i, dw_i);
    rpy::strain_disturbance(-r, kA, E, du_j, dw_j);
    const Eigen::Vector3d dV = du_i - du_j;  // disturbance of the relative velocity
    const Eigen::Vector3d Er = E * r;
    const double A = 5 * std::pow(rho, -3) - 8 * std::pow(rho, -5), B = (16.0 / 3.0) * std::pow(rho, -5);
    const Eigen::Vector3d expect = -(A * n * n.dot(Er) + B * (Er - n * n.dot(Er)));
    INFO("rho " << rho << " dV " << dV.transpose() << " expected " << expect.transpose());
    CHECK((dV - expect).norm() <= 1e-13 * expect.norm());
    // along the compressional axis the same holds with the opposite sign, and off the shear plane
    const Eigen::Vector3d m = Eigen::Vector3d(0.3, 0.8, -0.52).normalized();
    rpy::strain_disturbance(rho * m, kA, E, du_i, dw_i);
    rpy::strain_disturbance(-rho * m, kA, E, du_j, dw_j);
    const Eigen::Vector3d Em = E * (rho * m);
    const Eigen::Vector3d expect2 = -(A * m * m.dot(Em) + B * (Em - m * m.dot(Em)));
    CHECK((du_i - du_j - expect2).norm() <= 1e-13 * expect2.norm());
    // the rotation of each sphere is the same (even in r)
    CHECK((dw_i - dw_j).norm() <= 1e-15 * dw_i.norm());
  }
}

namespace {

/// omega_y / gamma-dot of a rigid doublet (spheres of radius 1 at centre distance rho, axis along x)
/// in u = z e_x, from the grand mobility and the shear disturbance: forces and torques on the two
/// spheres and the rigid motion (U, w) with no net force and torque.
double rigid_doublet_spin(double rho) {
  const std::vector<Eigen::Vector3d> x = {{-0.5 * rho, 0, 0}, {0.5 * rho, 0, 0}};
  const Eigen::MatrixXd M = rpy::grand_mobility(x, kA, kMu);
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  E(0, 2) = E(2, 0) = 0.5;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(18, 18);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(18);
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector3d du, dw;
    rpy::strain_disturbance(x[i] - x[1 - i], kA, E, du, dw);
    Eigen::Matrix3d X;  // X v = x_i cross v
    X << 0, -x[i].z(), x[i].y(), x[i].z(), 0, -x[i].x(), -x[i].y(), x[i].x(), 0;
    A.block(6 * i, 0, 6, 12) = M.block(6 * i, 0, 6, 12);
    A.block<3, 3>(6 * i, 12) = -Eigen::Matrix3d::Identity();
    A.block<3, 3>(6 * i, 15) = X;  // -(w x x_i)
    A.block<3, 3>(6 * i + 3, 15) = -Eigen::Matrix3d::Identity();
    b.segment<3>(6 * i) = -(Eigen::Vector3d(x[i].z(), 0, 0) + du);
    b.segment<3>(6 * i + 3) = -(Eigen::Vector3d(0, 0.5, 0) + dw);
    A.block<3, 3>(12, 6 * i) += Eigen::Matrix3d::Identity();
    A.block<3, 3>(15, 6 * i + 3) += Eigen::Matrix3d::Identity();
    A.block<3, 3>(15, 6 * i) += X;
  }
  const Eigen::VectorXd s = A.fullPivLu().solve(b);
  REQUIRE((A * s - b).norm() < 1e-12);
  return s(16);
}
}  // namespace

TEST_CASE("rpy: force-free spheres translated together keep their relative motion (Galilean invariance)", "[rpy]") {
  // u = gamma-dot z e_x is linear: shifting every sphere by c adds u(c) to every velocity and changes
  // nothing else, disturbance included.
  auto three = [](const std::string& flow, const std::string& name) {
    return test::make_sim(fmt::format(R"(
aggregate: {{type: test_points, positions: [0, 0, 0, 2.5e-6, 0, 1.0e-6, -1.0e-6, 2.0e-6, 2.2e-6]}}
interactions: []
observables: []
outputs: []
fluid: {{shear_rate_1_s: 265.259}}
flow: {}
integrator: {{type: overdamped}}
run: {{duration_strain: 0, checkpoint_interval_strain: 0}}
)",
                                      flow),
                          name);
  };
  auto sim = three("{type: rpy}", "rpy-galilei");
  const FlowModel& flow = sim->flow();
  ParticleState s = sim->state();
  const std::vector<Eigen::Vector3d> zero(3, Eigen::Vector3d::Zero());
  Motion m0, m1;
  flow.mobility(s, zero, zero, m0);
  const Eigen::Vector3d c(3e-6, -7e-6, 5e-6);
  for (auto& x : s.x) x += c;
  flow.mobility(s, zero, zero, m1);
  const double scale = 265.259 * 1e-6;
  for (int i = 0; i < 3; ++i) {
    CHECK((m1.v[i] - m0.v[i] - flow.undisturbed_velocity(c)).norm() < 1e-12 * scale);
    CHECK((m1.omega[i] - m0.omega[i]).norm() < 1e-12 * 265.259);
  }
  // and the disturbance is there: the spheres do not all follow u(x)
  CHECK((m0.v[1] - flow.undisturbed_velocity(sim->state().x[1])).norm() > 1e-3 * scale);
  // without it they do
  auto plain = three("{type: rpy, shear_disturbance: false}", "rpy-plain");
  Motion mp;
  plain->flow().mobility(plain->state(), zero, zero, mp);
  for (int i = 0; i < 3; ++i) CHECK((mp.v[i] - plain->flow().undisturbed_velocity(plain->state().x[i])).norm() < 1e-15 * scale);
}

namespace {
std::string rpy_doublet(double ft_ratio, const std::string& flow, double strain) {
  return test::bonded_doublet(ft_ratio, flow, "{type: overdamped}", strain);
}
}  // namespace

TEST_CASE("rpy: a rigid doublet tumbles with the period of the rigid-body solution of the same mobility", "[rpy]") {
  // An axisymmetric rigid body in simple shear follows a Jeffery orbit, phi' = -(gd/2)(1 - B cos 2 phi)
  // (Bretherton 1962), with period T = 4 pi / (gd sqrt(1 - B^2)); B = 1 - 2 omega_y(phi = 0)/gd from the
  // rigid-body solution above. The simulated doublet (F*t = 100: rigid to 1e-4) is held together by its
  // springs instead: after T/2 its axis must point along -x.
  const double rho = 2.00048;
  const double B = 1 - 2 * rigid_doublet_spin(rho);
  const double B_free = 1 - 8.0 / (1.5 * rho * rho + 8.0);  // free draining, same spheres
  WARN("rigid doublet: B = " << B << " with RPY (equivalent aspect ratio " << std::sqrt((1 + B) / (1 - B))
                             << "), " << B_free << " free draining");
  CHECK(B == Approx(0.6141).margin(2e-3));
  const double half = 0.5 * 4 * std::numbers::pi / std::sqrt(1 - B * B);  // strain of half a period
  auto sim = test::make_sim(rpy_doublet(100, "{type: rpy}", half), "rpy-doublet");
  sim->run();
  const Eigen::Vector3d p = (sim->state().x[1] - sim->state().x[0]).normalized();
  INFO("axis after half the period: " << p.transpose());
  CHECK(p.x() == Approx(-1.0).margin(5e-4));
  CHECK(std::abs(p.z()) < 3e-2);
  // the free-draining period is distinguishable: its doublet is elsewhere at that strain
  auto fd = test::make_sim(rpy_doublet(100, "{type: free_draining}", half), "rpy-doublet-fd");
  fd->run();
  const Eigen::Vector3d q = (fd->state().x[1] - fd->state().x[0]).normalized();
  CHECK(std::abs(q.z()) > 0.2);
}

TEST_CASE("rpy: the rigid-motion shielding of a held pair is 5/3 of free draining, of a far pair 1", "[rpy]") {
  // Two spheres held in the rigid-body motion of the shear, along its extensional axis (1, 0, 1)/sqrt 2:
  // the strain pulls them apart at gamma-dot r / 2 (free draining: each held with zeta gamma-dot r / 4).
  // With RPY and the strain coupling the holding force is (1 - A) E r over the relative mobility
  // 2 (1 - 3/(2r) + 1/r^3) / zeta, A = 5/r^3 - 8/r^5 (Batchelor & Green 1972; r in radii): at contact
  // 0.625 / 0.75 x 2 = 5/3 of free draining. By symmetry no torque is needed on that axis.
  auto ratio = [](double r_over_a) {
    const double h = 0.5 * r_over_a * 1e-6 / std::sqrt(2.0);
    auto sim = test::make_sim(fmt::format(R"(
aggregate: {{type: test_points, positions: [{}, 0, {}, {}, 0, {}]}}
interactions: []
observables: []
outputs: []
fluid: {{shear_rate_1_s: 265.259}}
flow: {{type: rpy}}
integrator: {{type: overdamped}}
run: {{duration_strain: 0, checkpoint_interval_strain: 0}}
)",
                                          -h, -h, h, h),
                              "rpy-shielding");
    return dynamic_cast<const RpyFlow&>(sim->flow()).rigid_motion_shielding(sim->state());
  };
  const double touching = ratio(2.0), far = ratio(200.0);
  const double A = 5.0 / 8.0 - 8.0 / 32.0, rel = 2.0 * (1.0 - 0.75 + 0.125);
  WARN("held pair: " << touching << " (analytic " << 2.0 * (1.0 - A) / rel << "), at 200 radii " << far);
  CHECK(touching == Approx(2.0 * (1.0 - A) / rel).epsilon(1e-9));
  CHECK(far == Approx(1.0).epsilon(0.01));
}

TEST_CASE("rpy: summary.json names the product's vector level", "[rpy]") {
  auto sim = test::make_sim(rpy_doublet(1, "{type: rpy}", 0.01), "rpy-level");
  const auto j = sim->run().summary;
  CHECK(j["flow"]["vector_level"] == simd::name(rpy::default_simd_level()));
}

TEST_CASE("rpy: an explicit integrator is refused with a clear error", "[rpy]") {
  try {
    test::make_sim(rpy_doublet(1, "{type: rpy}", 0.1), "rpy-explicit", {"integrator.type=semi_implicit"});
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::Contains("overdamped"));
  }
}

TEST_CASE("rpy: the validation configs pass", "[rpy]") {
  for (const char* f : {"rpy-sedimentation-along", "rpy-sedimentation-across", "rpy-doublet-drag", "rpy-aggregate-shielding"}) {
    LoadOptions opt;
    auto cfg = load_config(std::string(AGGFLOW_SOURCE_DIR) + "/configs/validation/" + f + ".yaml", opt,
                           test::test_registries());
    Simulation sim(std::move(cfg), test::test_registries(), test::scratch_dir(f), test::quiet_logger());
    sim.setup();
    const auto j = sim.run().summary;
    INFO(f << ": " << j["validation"].dump());
    REQUIRE(j.contains("validation"));
    CHECK(j["validation"]["passed"] == true);
    CHECK(j["validation"]["error"].get<double>() > 0.0);  // RPY is not exact: the stated error is there
  }
}
