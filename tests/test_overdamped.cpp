// The inertia-free implicit integrator (docs/integrators.md, "overdamped"): its continuous-time
// spring law against the explicit update, and its motions against analytic free-draining results.
#include "modules/interactions/tangential_spring.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <set>
#include <sstream>

using namespace aggflow;
using namespace aggflow::modules;

namespace {
Eigen::Vector3d random_vec(std::mt19937& g, double s) {
  std::normal_distribution<double> d(0.0, s);
  return {d(g), d(g), d(g)};
}
}  // namespace

TEST_CASE("spring rates are the dt -> 0 limit of the explicit spring update", "[overdamped]") {
  std::mt19937 g(7);
  spring::Settings st;
  const double R = 1e-6;
  for (int trial = 0; trial < 40; ++trial) {
    st.printed_lever = trial >= 20;  // either sliding lever (docs/interactions.md §4.6)
    const Eigen::Vector3d xi = random_vec(g, 3 * R);
    const Eigen::Vector3d n = random_vec(g, 1.0).normalized();
    const Eigen::Vector3d xj = xi + (2 * R + 0.5e-9) * n;
    const Eigen::Vector3d vi = random_vec(g, 1e-4), vj = random_vec(g, 1e-4);
    const Eigen::Vector3d wi = random_vec(g, 100.0), wj = random_vec(g, 100.0);
    Eigen::Vector3d xs = random_vec(g, 1e-8), xb = random_vec(g, 1e-8);
    xs -= n * n.dot(xs), xb -= n * n.dot(xb);
    double in[spring::kWidth] = {}, out[spring::kWidth] = {};
    for (int a = 0; a < 3; ++a) in[spring::kSlide + a] = xs[a], in[spring::kBend + a] = xb[a], in[spring::kNormal + a] = n[a];
    in[spring::kBonded] = 1.0;
    // The explicit update over dt from the same state, positions advanced by v dt (second order in dt).
    const double dt = 1e-9;
    spring::Load load;
    spring::update<true>(in, out, xi + vi * dt, xj + vj * dt, R, R, vi, vj, wi, wj, dt, st, load);
    Eigen::Vector3d fs, fb;
    for (int a = 0; a < 3; ++a) fs[a] = (out[spring::kSlide + a] - xs[a]) / dt, fb[a] = (out[spring::kBend + a] - xb[a]) / dt;
    Eigen::Vector3d ds, db;
    spring::rates(xi, xj, R, R, vi, vj, wi, wj, xs, xb, st, ds, db);
    INFO("trial " << trial << " slide " << ds.transpose() << " vs " << fs.transpose());
    CHECK((ds - fs).norm() <= 1e-4 * fs.norm() + 1e-12);
    INFO("bend " << db.transpose() << " vs " << fb.transpose());
    CHECK((db - fb).norm() <= 1e-4 * fb.norm() + 1e-12);
  }
}

// ---- motions through the whole integrator ----------------------------------------------------
#include "support.hpp"

#include <numbers>

namespace {
const char* kFree = R"(
aggregate: {type: test_points, positions: [0, 0, 2.0e-6]}
interactions: []
observables: []
outputs: []
fluid: {shear_rate_1_s: 265.259}
integrator: {type: overdamped}
run: {duration_s: 2.0e-4, dt_s: 2.0e-5, checkpoint_interval_strain: 0}
)";

std::string doublet(double ft_ratio, const std::string& integrator, double strain) {
  return test::bonded_doublet(ft_ratio, "{type: free_draining}", integrator, strain);
}

Eigen::Vector3d axis(const ParticleState& s) { return (s.x[1] - s.x[0]).normalized(); }

/// Reference aggregate 1 at F*n = 10 and the given F*t, free draining, overdamped, to `strain`; the
/// split law, with which the outcomes below were recorded.
std::string reference_aggregate(double ft_ratio, double strain) {
  return fmt::format(R"(
study: {{aggregate: 1, ffp_max_N: 1.0e-10, fn_ratio: 10, ft_ratio: {}}}
aggregate: {{type: tunable_fractal}}
interactions:
  - {{type: van_der_waals}}
  - {{type: born_repulsion}}
  - {{type: tangential_spring, form: split}}
flow: {{type: free_draining}}
integrator: {{type: overdamped}}
observables: [{{type: morphology}}]
outputs: []
run: {{duration_strain: {}, checkpoint_interval_strain: 0}}
)",
                     ft_ratio, strain);
}
}  // namespace

TEST_CASE("overdamped: a free sphere is advected at gamma-dot z and spins at gamma-dot/2", "[overdamped][rpy]") {
  // with either mobility: free draining, and RPY (one sphere: no pair terms, no disturbance)
  for (const char* flow : {"free_draining", "rpy"}) {
    INFO("flow " << flow);
    auto sim = test::make_sim(kFree, std::string("od-free-") + flow, {std::string("flow.type=") + flow});
    sim->run();
    const auto& s = sim->state();
    const double gd = 265.259, z = 2.0e-6;
    CHECK(s.x[0].x() == Approx(gd * z * 2.0e-4).epsilon(1e-9));
    CHECK(std::abs(s.x[0].y()) < 1e-18);
    CHECK(s.x[0].z() == Approx(z).epsilon(1e-12));
    CHECK(s.v[0].x() == Approx(gd * z).epsilon(1e-12));
    CHECK(s.omega[0].y() == Approx(0.5 * gd).epsilon(1e-12));
  }
}

TEST_CASE("overdamped: BDF stops at order 2 with a coupled mobility or inertia, at 5 for free draining", "[overdamped][rpy]") {
  // docs/integrators.md, "BDF order": the default follows the problem, a given max_order is used as given
  const auto order = [](const std::vector<std::string>& set, const char* name) {
    auto sim = test::make_sim(kFree, name, set);
    return sim->run().summary["overdamped"]["max_order"].get<int>();
  };
  CHECK(order({}, "od-order-free") == 5);
  CHECK(order({"flow.type=rpy"}, "od-order-rpy") == 2);
  CHECK(order({"integrator.inertia=true"}, "od-order-inertia") == 2);
  CHECK(order({"flow.type=rpy", "integrator.max_order=4"}, "od-order-rpy-4") == 4);
  CHECK(order({"integrator.max_order=3"}, "od-order-free-3") == 3);
}

TEST_CASE("overdamped with inertia: a sphere at rest relaxes to the flow in the Stokes times", "[overdamped]") {
  // m dv/dt = zeta (u - v): v = u (1 - e^-t/tau), x = x0 + u (t - tau (1 - e^-t/tau)), tau = m/zeta;
  // the spin alike to gamma-dot/2 with I/zeta_r (docs/integrators.md, "Inertia")
  const double rp = 1e-6, rho = 1000.0, mu = 1e-3, gd = 265.259, z = 2.0e-6;
  const double m = 4.0 / 3.0 * M_PI * rp * rp * rp * rho, zeta = 6.0 * M_PI * mu * rp;
  const double tau = m / zeta, tau_r = 0.4 * m * rp * rp / (8.0 * M_PI * mu * rp * rp * rp), t = 2.0 * tau;
  auto sim = test::make_sim(kFree, "od-free-inertia",
                            {"integrator.inertia=true", "integrator.atol_position_rel_gap=1e-9",
                             fmt::format("run.duration_s={:.17g}", t), fmt::format("run.dt_s={:.17g}", t / 8.0)});
  sim->run();
  const auto& s = sim->state();
  const double u = gd * z;
  CHECK(s.v[0].x() == Approx(u * (1.0 - std::exp(-t / tau))).epsilon(1e-5));
  CHECK(s.x[0].x() == Approx(u * (t - tau * (1.0 - std::exp(-t / tau)))).epsilon(1e-5));
  CHECK(s.omega[0].y() == Approx(0.5 * gd * (1.0 - std::exp(-t / tau_r))).epsilon(1e-5));
  CHECK(s.x[0].z() == Approx(z).epsilon(1e-12));
}

TEST_CASE("overdamped with inertia: light particles give the inertia-free limit, with rpy it is refused",
          "[overdamped]") {
  // (Ff/p)max = 1e-9 N, where the Stokes number is 6e-4: at a thousandth of the density the
  // inertial form must give the inertia-free Df
  auto run_with = [](std::vector<std::string> set, const char* name) {
    set.push_back("study.ffp_max_N=1.0e-9");
    auto sim = test::make_sim(reference_aggregate(0.1, 1.0), name, set);
    return sim->run().summary["df_final"].get<double>();
  };
  const double free = run_with({}, "od-inl-free");
  const double light = run_with({"integrator.inertia=true", "particles.density_kg_m3=1"}, "od-inl-light");
  CHECK(light == Approx(free).margin(2e-5));
  CHECK_THROWS_WITH(test::make_sim(kFree, "od-inl-rpy", {"integrator.inertia=true", "flow.type=rpy"})->run(),
                    Catch::Contains("needs a flow with the capability 'drag_relaxation'"));
}

TEST_CASE("overdamped with inertia follows the explicit update where inertia decides the outcome", "[overdamped]") {
  // Aggregate 5 at (F*n, F*t) = (1, 1), (Ff/p)max = 1e-9 N (studies/work-precision/overdamped-vs-explicit/README.md, "The
  // disagreements, one by one"): the explicit update keeps it whole through strain 25, the
  // inertia-free limit breaks it at strain 6.5, and so does the explicit update at 1e-10 N.
  const std::vector<std::string> study = {"study.aggregate=5", "study.ffp_max_N=1.0e-9", "study.fn_ratio=1",
                                          "study.ft_ratio=1", "observables[0].stop_on_breakage=true",
                                          "neighbors.skin_rel=0.5"};
  auto with = [&](std::vector<std::string> more) {
    more.insert(more.end(), study.begin(), study.end());
    return more;
  };
  auto free = test::make_sim(reference_aggregate(1, 7.0), "od-in5-free", with({}));
  CHECK(free->run().summary["broke"].get<bool>());
  auto inertial = test::make_sim(reference_aggregate(1, 7.0), "od-in5-inertia", with({"integrator.inertia=true"}));
  CHECK_FALSE(inertial->run().summary["broke"].get<bool>());
  // and the positions agree with the explicit update's at its step, 3e-9 s, at strain 3
  auto a = test::make_sim(reference_aggregate(1, 3.0), "od-in5-a", with({"integrator.inertia=true"}));
  a->run();
  auto e = test::make_sim(reference_aggregate(1, 3.0), "ex-in5", with({"integrator.type=semi_implicit", "run.dt_s=3e-9"}));
  e->run();
  auto f = test::make_sim(reference_aggregate(1, 3.0), "od-in5-f", with({}));
  f->run();
  double dev_inertia = 0.0, dev_free = 0.0;
  for (std::size_t i = 0; i < a->state().size(); ++i) {
    dev_inertia = std::max(dev_inertia, (a->state().x[i] - e->state().x[i]).norm());
    dev_free = std::max(dev_free, (f->state().x[i] - e->state().x[i]).norm());
  }
  INFO("largest distance to the explicit positions: with inertia " << dev_inertia << " m, without " << dev_free << " m");
  CHECK(dev_inertia < 0.2 * dev_free);
}

TEST_CASE("overdamped: a rigid doublet tumbles with the analytic free-draining period", "[overdamped]") {
  // Torque balance of two touching spheres (half-distance a) turning rigidly at omega e_y in
  // u = gamma-dot z e_x: 2 zeta a^2 (gd sin^2 phi - omega) + 2 zeta_r (gd/2 - omega) = 0, so the
  // period of the axis is T = 2 pi (zeta a^2 + zeta_r) / (gd sqrt(zeta_r/2 (zeta a^2 + zeta_r/2)))
  // (docs/integrators.md). F*t = 100 makes the bond rigid to 1e-4 (loads 5e-12 N, k_t 0.25 N/m).
  const double gd = 265.258, mu = 1e-3, R = 1e-6, a = 0.5 * 2.00048e-6;
  const double za2 = 6 * std::numbers::pi * mu * R * a * a, zr = 8 * std::numbers::pi * mu * R * R * R;
  const double T = 2 * std::numbers::pi * (za2 + zr) / (gd * std::sqrt(0.5 * zr * (za2 + 0.5 * zr)));
  const double half = 0.5 * T * gd;  // strain of half a period: the axis has turned by pi
  auto sim = test::make_sim(doublet(100, "{type: overdamped}", half), "od-doublet");
  sim->run();
  const Eigen::Vector3d p = axis(sim->state());
  INFO("axis after half the analytic period: " << p.transpose());
  CHECK(p.x() == Approx(-1.0).margin(2e-4));
  CHECK(std::abs(p.z()) < 2e-2);
  // A quarter period later than half (strain half + T/4 ... ) the axis is not back: the check above
  // is not met by any orientation-independent motion. At a quarter of the way the axis points
  // along the compressional diagonal region (phi between -pi/2 and -pi).
  auto q = test::make_sim(doublet(100, "{type: overdamped}", 0.25 * T * gd), "od-doublet-q");
  q->run();
  const Eigen::Vector3d pq = axis(q->state());
  CHECK(pq.z() < -0.5);
}

TEST_CASE("overdamped: a capped spring slides at (Ft)max as in the explicit scheme", "[overdamped]") {
  // F*t = 0.01: (Ft)max = 1e-12 N, well below the shear's tangential load on the doublet
  // (about 5e-12 N), so the springs sit at d_max and slide. The doublet then turns as under the
  // explicit update at its step (inertia plays no role at St = 6e-5).
  const double strain = 2.0;
  auto od = test::make_sim(doublet(0.01, "{type: overdamped}", strain), "od-capped");
  const RunResult r = od->run();
  auto ex = test::make_sim(doublet(0.01, "{type: semi_implicit, position_update: euler}", strain), "ex-capped",
                           {"run.dt_s=3e-9"});
  const RunResult e = ex->run();
  const Eigen::Vector3d p = axis(od->state()), q = axis(ex->state());
  INFO("overdamped " << p.transpose() << " explicit " << q.transpose());
  CHECK(std::acos(std::min(1.0, p.dot(q))) < 2e-3);
  CHECK(r.summary["tangential_spring"]["capped_spring_updates"].get<long long>() > 0);
  CHECK(e.summary["tangential_spring"]["capped_spring_updates"].get<long long>() > 0);
  // and not the rigid doublet's turn: sliding changed the motion
  auto rigid = test::make_sim(doublet(100, "{type: overdamped}", strain), "od-rigid");
  rigid->run();
  CHECK(std::acos(std::min(1.0, axis(rigid->state()).dot(p))) > 2e-2);
}

TEST_CASE("overdamped: the cap's relaxation time is bounded by the shear where the springs are weak", "[overdamped]") {
  // tau_slip = min(slip_time_rel zeta/k_t, slip_shear_rel d_max/(gamma-dot Rp)) (docs/integrators.md,
  // "The cap and the bond events"); the doublet's (Ff/p)max = 1e-10 N sets gamma-dot = 265.26 1/s.
  const double zeta = 6.0 * M_PI * 1e-3 * 1e-6, gd = 265.2582384864923, d_max = 0.04e-6, rp = 1e-6;
  auto tau_at = [&](double ft, const char* name, std::vector<std::string> set = {}) {
    auto sim = test::make_sim(doublet(ft, "{type: overdamped}", 0.5), name, set);
    const RunResult r = sim->run();
    return r.summary["overdamped"]["slip_time_s"].get<double>();
  };
  // F*t = 10: k_t = 2.5e-2 N/m, the drag's bound is the shorter
  CHECK(tau_at(10, "od-tau-10") == Approx(0.01 * zeta / 2.5e-2).epsilon(1e-9));
  // F*t = 0.01: k_t = 2.5e-5 N/m, the shear's bound is ten times shorter than the drag's
  CHECK(tau_at(0.01, "od-tau-001") == Approx(5e-3 * d_max / (gd * rp)).epsilon(1e-9));
  CHECK(tau_at(0.01, "od-tau-001-loose", {"integrator.slip_shear_rel=1"}) == Approx(0.01 * zeta / 2.5e-5).epsilon(1e-9));
}

TEST_CASE("overdamped: with the shear's bound on the cap, aggregate 1 at (1, 0.01) breaks where the explicit "
          "update at 1e-10 N does",
          "[overdamped]") {
  // The inertia-free limit of a case at 1e-9 N: the explicit update at (Ff/p)max = 1e-10 N (ten
  // times less inertia; at 1e-9 N inertia breaks it at strain 3.0) breaks it at
  // strain 48.29 (studies/work-precision/overdamped-vs-explicit/README.md, "The disagreements, one by one"); with the drag's bound
  // alone the cap's excess delayed the springs' unloading and the trajectory parted from it before
  // strain 20. The breakage is converged in the cap's sharpness: slip_time_rel 1.5e-3 to 1e-4 all
  // give 48.28.
  auto sim = test::make_sim(reference_aggregate(0.01, 50.0), "od-a1-ft001",
                            {"study.ffp_max_N=1.0e-9", "study.fn_ratio=1", "observables[0].stop_on_breakage=true",
                             "neighbors.skin_rel=0.5"});
  const RunResult r = sim->run();
  REQUIRE(r.summary["broke"].get<bool>());
  CHECK(r.summary["strain"].get<double>() == Approx(48.29).margin(0.25));
}

TEST_CASE("overdamped: the inertia-free limit depends on the force ratios only", "[overdamped][rpy]") {
  // (F*n, F*t) = (10, 0.1) at (Ff/p)max = 1e-9 N and 1e-11 N (shear rates 100x apart): the same
  // Df against strain, and the same shape; with either mobility (the sweeps run one case per
  // force-ratio row for both: docs/studies.md, "Cases that share their force ratios").
  const std::string flow = GENERATE(as<std::string>{}, "free_draining", "rpy");
  INFO("flow " << flow);
  auto run_at = [&](const std::string& ffp, const std::string& name) {
    auto sim = test::make_sim(reference_aggregate(0.1, 1.5), name + "-" + flow,
                              {"study.ffp_max_N=" + ffp, "flow.type=" + flow});
    const RunResult r = sim->run();
    return std::make_pair(r.summary["df_final"].get<double>(), sim->state().x);
  };
  const auto [df9, x9] = run_at("1.0e-9", "od-inv-9");
  const auto [df11, x11] = run_at("1.0e-11", "od-inv-11");
  CHECK(df9 == Approx(df11).margin(1e-3));
  double dev = 0.0;
  for (std::size_t i = 0; i < x9.size(); ++i) dev = std::max(dev, (x9[i] - x11[i]).norm());
  CHECK(dev < 0.01e-6);
}

TEST_CASE("overdamped: the preconditioner holds the stiff springs' coupling to the positions", "[overdamped]") {
  // Reference aggregate 1 with stiff springs (F*t = 10): without the springs' blocks in the
  // preconditioner, GMRES took 9.2 iterations per Newton iteration and 64 % of the steps had a
  // Newton failure (studies/work-precision/README.md); with them, about 3 and 3 %.
  // At CVODE's own GMRES tolerance, at which those figures were taken (the default, 0.5, needs fewer).
  auto sim = test::make_sim(reference_aggregate(10, 0.5), "od-precond",
                            {"neighbors.skin_rel=0.5", "integrator.linear_tolerance=0.05"});
  const RunResult r = sim->run();
  const auto& od = r.summary["overdamped"];
  const double newton = od["newton_iterations"].get<double>(), steps = od["internal_steps"].get<double>();
  INFO("Krylov per Newton " << od["krylov_iterations"].get<double>() / newton << ", Newton failures per step "
                            << od["newton_failures"].get<double>() / steps);
  CHECK(od["krylov_iterations"].get<double>() / newton < 4.5);
  CHECK(od["newton_failures"].get<double>() / steps < 0.15);
}

TEST_CASE("overdamped: the reduced preconditioner solve inverts I - gamma J", "[overdamped]") {
  // With a set-up at every step, the preconditioner is the Newton matrix of that step but for the
  // terms it leaves out (of order |xi|/r): GMRES then converges in about one iteration. A solve
  // through the positions and spins that did not invert the full matrix (a wrong block, a wrong
  // sign) takes several (docs/integrators.md, "Solver"). At CVODE's own GMRES tolerance: a looser
  // one would let a wrong preconditioner pass with fewer iterations.
  auto sim = test::make_sim(reference_aggregate(10, 0.5), "od-reduced",
                            {"neighbors.skin_rel=0.5", "integrator.setup_interval_steps=1",
                             "integrator.linear_tolerance=0.05"});
  const RunResult r = sim->run();
  const auto& od = r.summary["overdamped"];
  const double newton = od["newton_iterations"].get<double>();
  INFO("Krylov per Newton " << od["krylov_iterations"].get<double>() / newton);
  CHECK(od["krylov_iterations"].get<double>() / newton < 1.3);
}

TEST_CASE("overdamped: a looser GMRES tolerance saves Krylov iterations, not accuracy", "[overdamped]") {
  // linear_tolerance is CVODE's epslin: at 0.5 (the default) GMRES stops ten times earlier than at
  // CVODE's 0.05, and the Newton iteration makes up the rest (docs/integrators.md, "Solver").
  auto run_at = [](const std::string& tol, const std::string& name) {
    auto sim = test::make_sim(reference_aggregate(0.1, 1.5), name, {"integrator.linear_tolerance=" + tol});
    const RunResult r = sim->run();
    return std::make_pair(r.summary["df_final"].get<double>(), r.summary["overdamped"]);
  };
  const auto [df_tight, od_tight] = run_at("0.05", "od-lintol-tight");
  const auto [df_loose, od_loose] = run_at("0.5", "od-lintol-loose");
  const auto per_newton = [](const nlohmann::json& od) {
    return od["krylov_iterations"].get<double>() / od["newton_iterations"].get<double>();
  };
  INFO("Krylov per Newton " << per_newton(od_tight) << " at 0.05, " << per_newton(od_loose) << " at 0.5");
  CHECK(per_newton(od_loose) < 0.9 * per_newton(od_tight));
  CHECK(df_loose == Approx(df_tight).margin(1e-4));
}

TEST_CASE("overdamped: cap_mode reset replaces a spring at d_max as the explicit scheme does", "[overdamped]") {
  // The doublet of the slide test with springs that reset at d_max: a sawtooth of the force between
  // 0 and (Ft)max, so less mean resistance than sliding at the cap. Both integrators turn it alike;
  // it turns differently from the sliding springs.
  const double strain = 2.0;
  const std::vector<std::string> reset{"interactions[2].cap_mode=reset"};
  auto od = test::make_sim(doublet(0.01, "{type: overdamped}", strain), "od-reset", reset);
  const RunResult r = od->run();
  auto ex = test::make_sim(doublet(0.01, "{type: semi_implicit, position_update: euler}", strain), "ex-reset",
                           {"run.dt_s=3e-9", reset[0]});
  ex->run();
  auto slide = test::make_sim(doublet(0.01, "{type: overdamped}", strain), "od-slide");
  slide->run();
  const Eigen::Vector3d p = axis(od->state()), q = axis(ex->state()), s = axis(slide->state());
  INFO("reset: overdamped " << p.transpose() << ", explicit " << q.transpose() << "; slide " << s.transpose());
  CHECK(r.summary["overdamped"]["spring_resets"].get<long long>() > 10);
  CHECK(std::acos(std::min(1.0, p.dot(q))) < 2e-3);
  CHECK(std::acos(std::min(1.0, p.dot(s))) > 0.1);  // 0.24 rad measured
}

TEST_CASE("overdamped: the two-spring form, cap_mode lose and the printed lever turn a doublet as the explicit scheme does",
          "[overdamped]") {
  // The doublet of the slide test (springs at d_max) with the study's two springs (sliding strength
  // 2 k_t d_max, one budget with bending), and with springs that are lost at d_max (the pair then
  // turns as two spheres held by the normal bond only).
  const double strain = 2.0;
  auto slide = test::make_sim(doublet(0.01, "{type: overdamped}", strain), "od-split");
  slide->run();
  const Eigen::Vector3d s = axis(slide->state());
  for (const std::string reading : {"form=two_spring", "cap_mode=lose", "lever=printed"}) {
    INFO(reading);
    const std::string set = "interactions[2]." + reading;
    auto od = test::make_sim(doublet(0.01, "{type: overdamped}", strain), "od-" + reading, {set});
    const RunResult r = od->run();
    auto ex = test::make_sim(doublet(0.01, "{type: semi_implicit, position_update: euler}", strain), "ex-" + reading,
                             {"run.dt_s=3e-9", set});
    ex->run();
    const Eigen::Vector3d p = axis(od->state()), q = axis(ex->state());
    INFO("overdamped " << p.transpose() << ", explicit " << q.transpose() << "; split slide " << s.transpose());
    CHECK(std::acos(std::min(1.0, p.dot(q))) < 2e-3);
    if (reading != "lever=printed") CHECK(std::acos(std::min(1.0, p.dot(s))) > 2e-2);  // (lever: an h = 5e-4 effect)
    if (reading == "cap_mode=lose") {
      CHECK(r.summary["overdamped"]["springs_lost"].get<long long>() >= 1);
      CHECK(r.summary["tangential_spring"]["bonded_pairs"].get<long long>() == 0);
    }
  }
}

TEST_CASE("overdamped: a spring event found beyond the output time is taken up again after it", "[overdamped]") {
  // Regression: a spring that reached d_max after the output time was reset or lost there, and the
  // solver restarted at that later time; when it lay beyond the next output as well, that output had
  // no interpolant (CVodeGetDky failed, 17 of 70 cases of sweep-cap-lose.yaml). Now the solver
  // restarts at the output from its interpolant and finds the event again. This case reached it at
  // strain 6.76.
  auto sim = test::make_sim(reference_aggregate(0.01, 7.0), "od-event-beyond-output",
                            {"study.ffp_max_N=1.0e-9", "study.fn_ratio=1", "neighbors.skin_rel=0.5",
                             "interactions[2].cap_mode=lose", "run.checkpoint_interval_strain=1"});
  const RunResult r = sim->run();
  CHECK(r.summary["status"].get<std::string>() == "completed");
  CHECK(r.summary["strain"].get<double>() == Approx(7.0).epsilon(1e-9));
  CHECK(r.summary["overdamped"]["springs_lost"].get<long long>() > 50);
}

TEST_CASE("overdamped: two laws of one kind report their events apart, under their blocks", "[overdamped]") {
  // Two tangential springs on the reference aggregate: each law's summary keys go under its block in
  // history_laws; a key both write is not given at the top level (it would hold the last law's).
  const auto run = [](const std::string& name, bool second) {
    std::string yaml = reference_aggregate(0.1, 0.5);
    if (second)
      yaml = std::regex_replace(yaml, std::regex("  - \\{type: tangential_spring, form: split\\}\n"),
                                "  - {type: tangential_spring, form: split}\n"
                                "  - {type: tangential_spring, form: two_spring, cap_mode: reset}\n");
    auto sim = test::make_sim(yaml, name);
    return sim->run().summary["overdamped"];
  };
  const auto one = run("od-one-law", false);
  REQUIRE(one["history_laws"].size() == 1);
  CHECK(one["history_laws"][0]["block"] == "interactions[2]");
  CHECK(one.contains("slip_time_s"));
  const auto two = run("od-two-laws", true);
  INFO(two.dump(1));
  REQUIRE(two["history_laws"].size() == 2);
  CHECK(two["history_laws"][0]["block"] == "interactions[2]");
  CHECK(two["history_laws"][1]["block"] == "interactions[3]");
  CHECK(two["history_laws"][1].contains("spring_resets"));
  CHECK(two["history_laws"][0].contains("slip_time_s"));
  CHECK_FALSE(two.contains("slip_time_s"));
}

TEST_CASE("overdamped: an accepted step that puts two spheres inside each other is undone and retried smaller",
          "[overdamped][.long]") {
  // Aggregate 3 at (F*n, F*t) = (100, 1), (Ff/p)max = 1e-11 N, the default two_spring law, as the
  // grid runs it: at strain 2164.9 (revolution 172) one step's Newton iteration converged with a
  // bonded pair 0.29 nm inside each other, and the restart at a bond-separation root in that step
  // failed without recovery (CV_FIRST_RHSFUNC_ERR). The step is undone and retried from its start.
  // About 40 s.
  LoadOptions opt;
  opt.overrides = {"study.aggregate=3", "study.ffp_max_N=1.0e-11", "study.fn_ratio=100", "study.ft_ratio=1",
                   "run.until_steady=false", "run.duration_strain=2166", "outputs=[]"};
  RunConfig cfg = load_config(std::string(AGGFLOW_SOURCE_DIR) + "/configs/reference-overdamped.yaml", opt,
                              test::test_registries());
  Simulation sim(cfg, test::test_registries(), test::scratch_dir("od-overlap-rollback"), test::quiet_logger());
  sim.setup();
  const RunResult r = sim.run();
  CHECK(r.summary["status"].get<std::string>() == "completed");
  CHECK(r.summary["strain"].get<double>() == Approx(2166.0).epsilon(1e-9));
  CHECK(r.summary["overdamped"]["overlap_rollbacks"].get<long long>() >= 1);
}

TEST_CASE("overdamped: a pair pulled beyond bond_gap loses its springs at the crossing, as in the explicit scheme",
          "[overdamped]") {
  // A doublet along z with a weak normal bond (F*n = 0.01) turns into the extensional axis of the
  // shear and is pulled apart. Its springs go where the gap crosses bond_gap_m: a root of the
  // integrator (docs/integrators.md, bond events), not a jump of the right-hand side that BDF steps
  // over. The spheres then drift apart along the streamlines as under the explicit update.
  const double a = 0.5 * 2.00048e-6;
  const auto yaml = [&](const std::string& integrator) {
    return fmt::format(R"(
study: {{aggregate: 1, ffp_max_N: 1.0e-10, fn_ratio: 0.01, ft_ratio: 1}}
aggregate: {{type: test_points, positions: [0, 0, {}, 0, 0, {}]}}
interactions:
  - {{type: van_der_waals}}
  - {{type: born_repulsion}}
  - {{type: tangential_spring}}
flow: {{type: free_draining}}
integrator: {}
observables: []
outputs: []
run: {{duration_strain: 1.5, checkpoint_interval_strain: 0}}
)",
                       -a, a, integrator);
  };
  auto od = test::make_sim(yaml("{type: overdamped}"), "od-separation");
  const RunResult r = od->run();
  auto ex = test::make_sim(yaml("{type: semi_implicit, position_update: euler}"), "ex-separation", {"run.dt_s=3e-9"});
  ex->run();
  const auto gap = [](const ParticleState& s) { return (s.x[1] - s.x[0]).norm() - s.radius[0] - s.radius[1]; };
  const double g_od = gap(od->state()), g_ex = gap(ex->state());
  INFO("final gap: overdamped " << g_od << " m, explicit " << g_ex << " m");
  CHECK(r.summary["overdamped"]["bond_separation_events"].get<long long>() == 1);
  CHECK(r.summary["tangential_spring"]["bonded_pairs"].get<long long>() == 0);
  CHECK(g_od > 10 * 1e-9);  // well beyond bond_gap_m
  CHECK(g_od == Approx(g_ex).epsilon(2e-3));
}

namespace {
/// What an integrator's source may not do: include a header of a concrete component (modules/
/// interactions, modules/flow) or cast to a type that is not a kernel interface (declared under
/// core/include/aggflow). One line per offence.
std::vector<std::string> model_knowledge(const std::string& file, const std::string& text,
                                         const std::set<std::string>& kernel_types) {
  std::vector<std::string> bad;
  static const std::regex include(R"re(#\s*include\s*["<](modules/(interactions|flow)/[^">]*)[">])re");
  static const std::regex cast(R"re(dynamic_cast\s*<\s*(const\s+)?([A-Za-z_][A-Za-z_0-9:]*))re");
  for (std::sregex_iterator it(text.begin(), text.end(), include), end; it != end; ++it)
    bad.push_back(file + " includes " + (*it)[1].str());
  for (std::sregex_iterator it(text.begin(), text.end(), cast), end; it != end; ++it) {
    std::string type = (*it)[2].str();
    if (const auto c = type.rfind("::"); c != std::string::npos) type = type.substr(c + 2);
    if (!kernel_types.count(type)) bad.push_back(file + " casts to " + type + ", not a kernel interface");
  }
  return bad;
}
std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST_CASE("integrators know no model: no include of an interaction or flow, no cast to a concrete component",
          "[overdamped]") {
  namespace fs = std::filesystem;
  const fs::path src(AGGFLOW_SOURCE_DIR);
  std::set<std::string> kernel_types;  // the classes and structs the kernel's headers declare
  static const std::regex decl(R"re(\b(class|struct)\s+([A-Za-z_][A-Za-z_0-9]*))re");
  for (const auto& e : fs::directory_iterator(src / "core/include/aggflow")) {
    const std::string t = read_text(e.path());
    for (std::sregex_iterator it(t.begin(), t.end(), decl), end; it != end; ++it) kernel_types.insert((*it)[2].str());
  }
  REQUIRE(kernel_types.count("DeclaresHistory"));
  REQUIRE(kernel_types.count("DragRelaxation"));
  // the check finds what it looks for
  CHECK(model_knowledge("x.cpp", "#include \"modules/interactions/tangential_spring.hpp\"", kernel_types).size() == 1);
  CHECK(model_knowledge("x.cpp", "#include \"modules/flow/free_draining/free_draining.hpp\"", kernel_types).size() == 1);
  CHECK(model_knowledge("x.cpp", "dynamic_cast<const FreeDraining*>(&flow)", kernel_types).size() == 1);
  CHECK(model_knowledge("x.cpp", "dynamic_cast<const aggflow::DragRelaxation*>(&flow)", kernel_types).empty());
  std::vector<std::string> bad;
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(src / "modules/integrators")) {
    if (!e.is_regular_file()) continue;
    ++files;
    for (auto& b : model_knowledge(e.path().filename().string(), read_text(e.path()), kernel_types)) bad.push_back(b);
  }
  CHECK(files >= 6);
  for (const auto& b : bad) UNSCOPED_INFO(b);
  CHECK(bad.empty());
}

namespace {
/// tangential_spring with its continuous form but without its analytic derivative blocks: overdamped
/// then preconditions its slots with coloured finite differences, as it does a plugin's law.
class WithoutBlocks final : public HistoryDynamics {
 public:
  explicit WithoutBlocks(HistoryDynamics& f) : f_(f) {}
  std::size_t width() const override { return f_.width(); }
  std::vector<HistoryVariable> variables() const override { return f_.variables(); }
  double existence_gap() const override { return f_.existence_gap(); }
  void set_scales(const HistoryScales& s) override { f_.set_scales(s); }
  double relaxation_time() const override { return f_.relaxation_time(); }
  double tolerance_scale(std::size_t k) const override { return f_.tolerance_scale(k); }
  bool load(const double* row, double* slot, std::uint8_t& mode) const override { return f_.load(row, slot, mode); }
  void clear(double* row) const override { f_.clear(row); }
  void unpack(const ParticleState& t, const HistorySlots& sl, const double* y, ContactHistory& h) const override {
    f_.unpack(t, sl, y, h);
  }
  void rates(const HistoryKinematics& k, const HistorySlots& sl, const double* y, double* yd) const override {
    f_.rates(k, sl, y, yd);
  }
  std::unique_ptr<HistoryJacobian> jacobian() const override { return nullptr; }

 private:
  HistoryDynamics& f_;
};
class SpringByDifferences final : public InteractionModel, public DeclaresHistory {
 public:
  static void declare(ParamDecl& d) { TangentialSpring::declare(d); }
  SpringByDifferences(const Params& p, const Scene& s) : spring_(p, s), form_(spring_.continuous_history()) {}
  unsigned hooks() const override { return spring_.hooks(); }
  double cutoff_gap(double ri, double rj) const override { return spring_.cutoff_gap(ri, rj); }
  double tangential_stiffness() const override { return spring_.tangential_stiffness(); }
  std::size_t history_width() const override { return spring_.history_width(); }
  void bind_history(std::size_t offset) override { spring_.bind_history(offset); }
  void add_forces(const ParticleState& s, const PairView& pv, ForceAccumulator& acc, const Clock& c) const override {
    spring_.add_forces(s, pv, acc, c);
  }
  void commit(const ParticleState& s, const PairView& pv, const Tally& t, const Clock& c) override {
    spring_.commit(s, pv, t, c);
  }
  HistoryDynamics& continuous_history() override { return form_; }

 private:
  TangentialSpring spring_;
  WithoutBlocks form_;
};
}  // namespace

TEST_CASE("overdamped: coloured finite-difference blocks precondition a law as its analytic ones do",
          "[overdamped]") {
  auto& reg = test::test_registries();
  if (!reg.interactions.find("test_spring_by_differences"))
    reg.interactions.add<SpringByDifferences>("test_spring_by_differences", "test: tangential_spring, no blocks");
  // Reference aggregate 1 to strain 1 (contacts form and springs load): the same law, its
  // preconditioner blocks analytic or by finite differences of its rates and forces
  auto run = [](const std::vector<std::string>& set, const char* name) {
    auto sim = test::make_sim(reference_aggregate(0.1, 1.0), name, set);
    auto s = sim->run().summary;
    return std::make_pair(std::move(sim), s);
  };
  auto [a, sa] = run({}, "od-fd-analytic");
  auto [f, sf] = run({"interactions[2].type=test_spring_by_differences"}, "od-fd-differences");
  // the same law: a preconditioner changes the solver's path within its tolerances, not the result
  // (the criterion of the GMRES tolerance's test above: Df within 1e-4)
  double dev = 0.0;
  for (std::size_t i = 0; i < a->state().size(); ++i) dev = std::max(dev, (a->state().x[i] - f->state().x[i]).norm());
  INFO("largest distance between the two runs' positions " << dev << " m");
  CHECK(sf["df_final"].get<double>() == Approx(sa["df_final"].get<double>()).margin(1e-4));
  // and the same work: blocks that were wrong would leave GMRES and Newton to make up for them
  const auto& oa = sa["overdamped"];
  const auto& of = sf["overdamped"];
  INFO("Krylov iterations: analytic " << oa["krylov_iterations"] << ", differences " << of["krylov_iterations"]);
  CHECK(of["krylov_iterations"].get<double>() < 1.2 * oa["krylov_iterations"].get<double>());
  CHECK(of["newton_failures"].get<double>() <= 1.2 * oa["newton_failures"].get<double>() + 5);
}
