// The immersed boundary (docs/ibm.md): kernel, markers, and the coupled `lbm_ibm` flow against the
// references of docs/ibm.md: drag in a periodic array (Sangani & Acrivos), torque on a fixed sphere
// in shear, spin of a torque-free sphere, advection of a free sphere, shielding of two spheres in
// line, momentum conservation between fluid and particles.
#include "tests/test_ibm_support.hpp"

#include "aggflow/error.hpp"
#include "modules/flow/lbm/register_lbm.hpp"

using namespace aggflow::test_ibm;

namespace {

/// Fixed spheres of radius R (dx) in a periodic box driven by a uniform body force g (lattice units),
/// started from the expected mean flow; returns the flow after `steps` lattice steps.
struct DragRun {
  std::unique_ptr<LbmIbmFlow> flow;
  ParticleState s;
};

DragRun drag_run(double R, int nx, int ny, int nz, const std::vector<Eigen::Vector3d>& centres_dx, double retraction,
                 int steps, double K_guess, double tau = 1.0) {
  const double g = 1e-6;
  std::vector<std::pair<std::string, ParamValue>> set = {
      {"nx", (long long)nx}, {"ny", (long long)ny}, {"nz", (long long)nz}, {"resolution", R}, {"tau", tau},
      {"boundary", std::string("periodic")}, {"initial", std::string("rest")},
      {"body_force_N_m3", Eigen::Vector3d(force_density_si(g, R, tau), 0, 0)}, {"fixed", true},
      {"ibm_validation", std::string("sphere_drag")}};
  if (retraction >= 0) set.push_back({"retraction", retraction});
  auto p = ibm_params(set);
  auto sc = ibm_scene(0.0);
  DragRun r;
  r.flow = std::make_unique<LbmIbmFlow>(p, sc);
  const double dx = 1e-6 / R;
  for (const auto& c : centres_dx) r.s.add_sphere(c * dx, 1e-6, 1000);
  r.flow->setup(sc, r.s);
  const double vol = double(nx) * ny * nz, np = double(centres_dx.size());
  const double U0 = g * vol / np / (6 * std::numbers::pi * (tau - 0.5) / 3.0 * R * K_guess);
  r.flow->lbm().solver().initialize([&](int, int, int) {
    NodeState n;
    n.u = {U0, 0, 0};
    return n;
  });
  Clock c;
  c.dt = r.flow->lbm().units().dt;
  for (int k = 0; k < steps; ++k) dem_step(*r.flow, r.s, c, false);
  return r;
}

nlohmann::json summary_of(const FlowModel& f) {
  nlohmann::json j;
  f.summary(j);
  return j;
}

/// A sphere of radius R (dx) in simple shear between moving walls (cubic box of n nodes), lattice
/// speed-up S; `fixed`, or free (integrated); z0 the centre height in dx.
struct ShearRun {
  std::unique_ptr<LbmIbmFlow> flow;
  ParticleState s;
  Clock c;
};

ShearRun shear_run(double R, int n, bool fixed, double z0_dx, double S, int steps,
                   std::vector<std::pair<std::string, ParamValue>> extra = {}) {
  std::vector<std::pair<std::string, ParamValue>> set = {
      {"nx", (long long)n}, {"ny", (long long)n}, {"nz", (long long)n}, {"resolution", R}, {"tau", 1.0},
      {"boundary", std::string("walls")}, {"initial", std::string("shear")}, {"fixed", fixed},
      {"lattice_speedup", S}, {"particle_reynolds_max", 1.0}, {"aggregate_reynolds_max", 1.0}};
  for (auto& e : extra) set.push_back(e);
  auto p = ibm_params(set);
  auto sc = ibm_scene(265.259);
  ShearRun r;
  r.flow = std::make_unique<LbmIbmFlow>(p, sc);
  r.s.add_sphere({0, 0, z0_dx * 1e-6 / R}, 1e-6, 1000);
  if (!fixed) {
    r.s.v[0] = {265.259 * r.s.x[0].z(), 0, 0};
  }
  r.flow->setup(sc, r.s);
  r.c.dt = r.flow->lbm().units().dt;
  r.c.shear_rate = 265.259;
  for (int k = 0; k < steps; ++k) dem_step(*r.flow, r.s, r.c, !fixed);
  return r;
}

}  // namespace

TEST_CASE("ibm: Roma 3-point kernel has unit sum, zero first moment and sum of squares 1/2", "[ibm]") {
  for (double s : {0.0, 0.1, 0.25, 0.5, 0.73, 0.99}) {
    auto st = roma_stencil(10.0 + s);
    double w0 = 0, w1 = 0, w2 = 0;
    for (int k = 0; k < 3; ++k) {
      const double d = st.first + k - (10.0 + s);
      CHECK(std::abs(d) <= 1.5);
      w0 += st.w[k];
      w1 += st.w[k] * d;
      w2 += st.w[k] * st.w[k];
    }
    CHECK(w0 == Approx(1.0).margin(1e-14));
    CHECK(w1 == Approx(0.0).margin(1e-14));
    CHECK(w2 == Approx(0.5).margin(1e-14));  // a property of this kernel: sum phi^2 = 1/2 for every shift
  }
  CHECK(roma_phi(0.0) == Approx(2.0 / 3.0));
  CHECK(roma_phi(1.5) == Approx(0.0).margin(1e-15));
  CHECK(roma_phi(2.0) == 0.0);
  // continuity at r = 1/2
  CHECK(roma_phi(0.5 - 1e-9) == Approx(roma_phi(0.5 + 1e-9)).margin(1e-8));
}

TEST_CASE("ibm: Fibonacci markers: areas sum to 4 pi r^2, points on the shell, near-uniform", "[ibm]") {
  for (double r : {2.0, 3.64, 5.0}) {
    const int n = marker_count(r, 0.8);
    auto sh = fibonacci_shell(r, n);
    REQUIRE(static_cast<int>(sh.offsets.size()) == n);
    CHECK(sh.area * n == Approx(4 * std::numbers::pi * r * r));
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double dmin = 1e9, dmax = 0;
    for (std::size_t a = 0; a < sh.offsets.size(); ++a) {
      CHECK(sh.offsets[a].norm() == Approx(r));
      sum += sh.offsets[a];
      double nn = 1e9;
      for (std::size_t b = 0; b < sh.offsets.size(); ++b)
        if (a != b) nn = std::min(nn, (sh.offsets[a] - sh.offsets[b]).norm());
      dmin = std::min(dmin, nn);
      dmax = std::max(dmax, nn);
    }
    CHECK(sum.norm() / (n * r) < 2e-3);   // centroid at the centre
    CHECK(dmax < 0.8 * 1.25);              // nearest-neighbour distance close to the spacing
    CHECK(dmin > 0.8 * 0.6);
  }
  auto shells = particle_shells(5.0, 0.8, 0.36, 1, "fibonacci");
  REQUIRE(shells.size() == 2);
  CHECK(shells[0].radius == Approx(4.64));
  CHECK(shells[1].radius == Approx(3.84));
}

TEST_CASE("ibm: registers as flow 'lbm_ibm' with the lbm parameters and its own", "[ibm]") {
  Registries r;
  register_lbm(r);
  auto* info = r.flows.find("lbm_ibm");
  REQUIRE(info);
  CHECK(info->doc_page == "ibm.md");
  for (auto k : {"tau", "boundary", "resolution", "marker_spacing", "retraction", "inner_layers", "forcing_iterations",
                 "lattice_speedup", "fixed", "ibm_validation"})
    CHECK(info->params.find(k) != nullptr);
  for (const auto& s : info->params.specs()) CHECK(!s.doc.empty());
}

TEST_CASE("ibm: particle Reynolds number above the bound is refused naming it", "[ibm]") {
  auto p = ibm_params({{"nx", 8LL}, {"ny", 8LL}, {"nz", 8LL}, {"tau", 1.0}, {"lattice_speedup", 1000.0}});
  auto sc = ibm_scene(265.259);
  LbmIbmFlow f(p, sc);
  ParticleState s;
  s.add_sphere({0, 0, 0}, 1e-6, 1000);
  try {
    f.setup(sc, s);
    FAIL("not refused");
  } catch (const NumericalError& e) {
    CHECK_THAT(e.what(), Catch::Contains("particle_reynolds_max"));
  }
}

TEST_CASE("ibm: the default retraction follows tau, the drag stays within 2 % away from tau = 1", "[ibm]") {
  // The interface's offset was measured at tau = 0.65, 0.8, 1, 1.5 (docs/ibm.md); tau = 0.7 and
  // 1.3 lie between the table's points, R = 3 dx is not the resolution used for the table.
  CHECK(hydrodynamic_offset_dx(1.0) == Approx(0.36));
  CHECK(hydrodynamic_offset_dx(0.5001) == Approx(hydrodynamic_offset_dx(0.65)));  // held outside the table
  for (double t : {0.7, 0.9, 1.2, 1.4}) CHECK(hydrodynamic_offset_dx(t) < hydrodynamic_offset_dx(t - 0.1));
  for (double tau : {0.7, 1.3}) {
    INFO("tau = " << tau);
    // as many viscous times as 400 steps at tau = 1
    const int steps = static_cast<int>(400 * 0.5 / (tau - 0.5));
    auto raw = drag_run(3, 12, 12, 12, {{0, 0, 0}}, 0.0, steps, 2.842 * 1.3, tau);
    const auto jr = summary_of(*raw.flow);
    CHECK(jr["validation"]["hydrodynamic_radius_offset_dx"].get<double>() == Approx(hydrodynamic_offset_dx(tau)).margin(0.03));
    auto def = drag_run(3, 12, 12, 12, {{0, 0, 0}}, -1.0, steps, 2.842, tau);
    const auto jd = summary_of(*def.flow);
    CHECK(jd["ibm"]["retraction_source"] == "measured offset at this tau");
    CHECK(jd["ibm"]["retraction_dx"].get<double>() == Approx(hydrodynamic_offset_dx(tau)));
    CHECK(jd["validation"]["error"].get<double>() < 0.02);
    // the fixed 0.36 dx of tau = 1 would leave the drag visibly off
    auto fixed036 = drag_run(3, 12, 12, 12, {{0, 0, 0}}, 0.36, steps, 2.842, tau);
    CHECK(summary_of(*fixed036.flow)["validation"]["error"].get<double>() > 0.04);
  }
}

TEST_CASE("ibm: drag on a fixed sphere in a periodic array against Sangani & Acrivos, two radii", "[ibm]") {
  struct Case {
    double R;
    int L;
    double Kref;
  };
  // chi = 2R/L = 0.5 (R = 4 and R = 3) and 0.25 (R = 2), 0.125 (R = 2)
  for (Case k : {Case{4, 16, 2.8420}, Case{3, 12, 2.8420}, Case{2, 16, 1.5304}, Case{2, 32, 1.2140}}) {
    auto raw = drag_run(k.R, k.L, k.L, k.L, {{0, 0, 0}}, 0.0, 400, k.Kref * 1.25);
    auto jr = summary_of(*raw.flow)["validation"];
    auto cal = drag_run(k.R, k.L, k.L, k.L, {{0, 0, 0}}, -1.0, 400, k.Kref);
    auto jc = summary_of(*cal.flow)["validation"];
    WARN("R = " << k.R << " dx, L = " << k.L << ": markers on R: K = " << jr["value"] << ", offset "
                << jr["hydrodynamic_radius_offset_dx"] << " dx; default retraction: K = " << jc["value"]
                << " (ref " << k.Kref << ")");
    CHECK(jr["reference"].get<double>() == Approx(k.Kref));
    // markers on the particle radius: the diffuse interface makes the sphere look bigger by ~0.36 dx
    CHECK(jr["hydrodynamic_radius_offset_dx"].get<double>() == Approx(0.36).margin(0.04));
    // the default retraction (0.36 dx) brings K to within 2 % of the reference
    CHECK(jc["error"].get<double>() < 0.02);
    CHECK(jc["passed"] == true);
    // quasi-steady: the force balances the body force on the whole box (to 3 %; the rest is still accelerating the fluid)
    const double Fbox = cal.flow->lbm().units().force_to_si(1e-6) * k.L * k.L * k.L;
    INFO("F = " << cal.flow->held()[0].force.x() << " N, body force on the box " << Fbox);
    CHECK(cal.flow->held()[0].force.x() == Approx(Fbox).epsilon(0.03));
  }
}

TEST_CASE("ibm: torque on a fixed sphere in shear is 8 pi mu R^3 gamma-dot / 2", "[ibm]") {
  auto r = shear_run(4, 32, true, 0.0, 100.0, 400);
  const double ref = 8 * std::numbers::pi * 1e-3 * 1e-18 * 0.5 * 265.259;
  const auto& h = r.flow->held()[0];
  WARN("T = " << h.torque.transpose() << " N m, ref " << ref << "; F = " << h.force.transpose());
  CHECK(h.torque.y() == Approx(ref).epsilon(0.03));
  CHECK(std::abs(h.torque.x()) < 1e-3 * ref);
  CHECK(std::abs(h.torque.z()) < 1e-3 * ref);
  // at the zero-velocity plane the sphere feels no net force
  CHECK(h.force.norm() < 1e-3 * 6 * std::numbers::pi * 1e-3 * 1e-6 * 265.259 * 1e-6);
}

TEST_CASE("ibm: a torque-free sphere in shear spins at gamma-dot / 2", "[ibm]") {
  auto r = shear_run(4, 32, false, 0.0, 100.0, 400);
  WARN("omega = " << r.s.omega[0].transpose() << " rad/s");
  CHECK(r.s.omega[0].y() == Approx(0.5 * 265.259).epsilon(0.02));
  CHECK(std::abs(r.s.omega[0].x()) < 1e-3 * 265.259);
  CHECK(std::abs(r.s.omega[0].z()) < 1e-3 * 265.259);
}

TEST_CASE("ibm: a freely moving sphere is advected with the flow at its centre", "[ibm]") {
  const double z0 = 5.0;  // dx above the zero-velocity plane
  auto r = shear_run(4, 32, false, z0, 100.0, 400);
  const double ref = 265.259 * r.s.x[0].z();
  WARN("v = " << r.s.v[0].transpose() << " m/s, gamma-dot z_c = " << ref);
  CHECK(r.s.v[0].x() == Approx(ref).epsilon(0.03));
  CHECK(std::abs(r.s.v[0].z()) < 0.02 * ref);
  CHECK(r.s.omega[0].y() == Approx(0.5 * 265.259).epsilon(0.03));
}

TEST_CASE("ibm: two spheres in line with the flow feel less drag than two far apart (shielding)", "[ibm]") {
  const double R = 3, mu = 1e-3, Rp = 1e-6;
  auto K_each = [&](double sep_dx) {
    auto r = drag_run(R, 32, 16, 16, {{-0.5 * sep_dx, 0, 0}, {0.5 * sep_dx, 0, 0}}, -1.0, 500, 2.5);
    const double U = r.flow->mean_fluid_velocity().x();
    const double F = 0.5 * (r.flow->held()[0].force.x() + r.flow->held()[1].force.x());
    return F / (6 * std::numbers::pi * mu * Rp * U);
  };
  const double close = K_each(2.5 * R);  // gap of half a diameter, one behind the other along x
  const double far = K_each(16.0);       // evenly spaced: the same as one sphere in a 16^3 cell
  WARN("K in line (centre distance 2.5 R) = " << close << ", far apart = " << far << ", ratio " << close / far);
  CHECK(close / far < 0.9);
  CHECK(far == Approx(sangani_acrivos_K(2 * R / 16.0)).epsilon(0.03));  // chi = 0.375
}

TEST_CASE("ibm: fluid and particle momentum are conserved (sub-stepped DEM, moving sphere)", "[ibm]") {
  const double R = 3, tau = 1.0;
  const double dtl = lattice_dt(R, tau);
  auto p = ibm_params({{"nx", 16LL}, {"ny", 16LL}, {"nz", 16LL}, {"resolution", R}, {"tau", tau},
                       {"boundary", std::string("periodic")}, {"initial", std::string("rest")}});
  auto sc = ibm_scene(0.0, dtl / 4);  // four DEM steps per lattice step
  LbmIbmFlow f(p, sc);
  ParticleState s;
  s.add_sphere({0.3e-7, -0.2e-7, 0.1e-7}, 1e-6, 3000.0);  // three times the fluid density
  const double v0 = 1e-3 * (1e-6 / R) / dtl;             // lattice velocity 1e-3
  s.v[0] = {v0, 0.3 * v0, -0.2 * v0};
  s.omega[0] = {0.0, 2e-4 / dtl, 0.0};
  f.setup(sc, s);
  REQUIRE(f.lbm().units().substeps == 4);
  Clock c;
  c.dt = dtl / 4;
  auto total = [&] {
    const auto& h = f.held()[0];
    const double meff = s.mass[0] - h.alpha;
    // end_step has recorded what the particle received through beta since the lattice step
    return Eigen::Vector3d(f.fluid_momentum() + meff * s.v[0] - f.owed_momentum());
  };
  const double m_alpha = s.mass[0] - s.mass[0] / 3.0;
  const Eigen::Vector3d P0 = m_alpha * s.v[0];
  double worst = 0;
  for (int k = 0; k < 4 * 150; ++k) {
    dem_step(f, s, c, true);
    if (k % 4 == 3) worst = std::max(worst, (total() - P0).norm() / P0.norm());
  }
  WARN("largest relative momentum error " << worst << ", particle velocity now " << s.v[0].transpose() << " (v0 " << v0 << ")");
  CHECK(f.held()[0].alpha == Approx(s.mass[0] / 3.0));
  CHECK(worst < 1e-9);
  CHECK(s.v[0].norm() < 0.9 * v0 * std::sqrt(1.13));  // the sphere is slowed by the fluid
}

TEST_CASE("ibm: lattice speed-up: torque and spin against S (measurement for docs/ibm.md)", "[ibm][.long]") {
  const double ref_T = 8 * std::numbers::pi * 1e-3 * 1e-18 * 0.5 * 265.259;
  std::printf("| S | lattice Re_p | lattice shear rate | T_y / (8 pi mu R^3 gd/2) | omega_y / (gd/2) |\n|---|---|---|---|---|\n");
  double T1 = 0;
  for (double S : {1.0, 10.0, 100.0, 300.0, 1000.0}) {
    auto fx = shear_run(4, 32, true, 0.0, S, 400, {{"mach_max", 0.2}});
    auto fr = shear_run(4, 32, false, 0.0, S, 400, {{"mach_max", 0.2}});
    const double T = fx.flow->held()[0].torque.y() / ref_T, w = fr.s.omega[0].y() / (0.5 * 265.259);
    if (S == 1.0) T1 = T;
    std::printf("| %g | %.3g | %.3g | %.5f | %.5f |\n", S, S * 265.259e-12 / 1e-6, fx.flow->lbm().units().shear_rate_lat, T, w);
    if (S <= 100.0) CHECK(T == Approx(T1).epsilon(1e-3));  // Stokes: the torque does not see S up to Re_p ~ 0.03
  }
}

TEST_CASE("ibm: momentum is conserved with the shared (total) hand-back, two moving spheres", "[ibm]") {
  const double R = 3, tau = 1.0;
  const double dtl = lattice_dt(R, tau);
  auto p = ibm_params({{"nx", 24LL}, {"ny", 16LL}, {"nz", 16LL}, {"resolution", R}, {"tau", tau},
                       {"boundary", std::string("periodic")}, {"initial", std::string("rest")},
                       {"momentum_correction", std::string("total")}});
  auto sc = ibm_scene(0.0, dtl / 3);
  LbmIbmFlow f(p, sc);
  ParticleState s;
  s.add_sphere({-1.2e-6, 0.1e-7, 0.0}, 1e-6, 2000.0);
  s.add_sphere({1.3e-6, -0.2e-7, 0.2e-7}, 1e-6, 2000.0);
  const double v0 = 1e-3 * (1e-6 / R) / dtl;
  s.v[0] = {v0, 0.2 * v0, 0.0};
  s.v[1] = {-0.5 * v0, 0.0, 0.3 * v0};
  f.setup(sc, s);
  Clock c;
  c.dt = dtl / 3;
  auto total = [&] {
    Eigen::Vector3d P = f.fluid_momentum() - f.owed_momentum();
    for (std::size_t i = 0; i < s.size(); ++i) {
      const auto& h = f.held()[i];
      P += (s.mass[i] - h.alpha) * s.v[i];  // end_step has recorded the momentum received through beta
    }
    return P;
  };
  Eigen::Vector3d P0 = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < s.size(); ++i) P0 += (s.mass[i] - s.mass[i] / 2.0) * s.v[i];
  double worst = 0;
  for (int k = 0; k < 3 * 100; ++k) {
    dem_step(f, s, c, true);
    if (k % 3 == 2) worst = std::max(worst, (total() - P0).norm() / P0.norm());
  }
  WARN("two spheres, total hand-back: largest relative momentum error " << worst);
  CHECK(worst < 1e-9);
}

namespace {
/// Two neutrally buoyant spheres (R = 2 dx, touching) held along the extensional axis of the shear,
/// (1, 0, 1)/sqrt 2, by a stiff central spring; returns the spring's tension over the free-draining
/// tension zeta gamma-dot d / 4 (each sphere dragged along the axis at gamma-dot d / 4 relative to
/// the fluid), averaged over the last 100 of 400 lattice steps after a warm-up.
double held_pair_tension_ratio(const std::string& correction, double hand_back_fraction = 0.1) {
  const double R = 2, gdot = 265.259, Rp = 1e-6, mu = 1e-3, d = 2.0 * Rp;
  auto p = ibm_params({{"nx", 24LL}, {"ny", 16LL}, {"nz", 24LL}, {"resolution", R}, {"tau", 1.0},
                       {"boundary", std::string("walls")}, {"initial", std::string("shear")},
                       {"momentum_correction", correction}, {"warmup_viscous_times", 3.0},
                       {"hand_back_fraction", hand_back_fraction}, {"aggregate_reynolds_max", 1.0}});
  auto sc = ibm_scene(gdot);
  LbmIbmFlow f(p, sc);
  ParticleState s;
  const Eigen::Vector3d e = Eigen::Vector3d(1, 0, 1).normalized();
  s.add_sphere(-0.5 * d * e, Rp, 1000.0);  // the lattice fluid's density: m - alpha = 0
  s.add_sphere(0.5 * d * e, Rp, 1000.0);
  f.setup(sc, s);
  Clock c;
  c.dt = f.lbm().units().dt;
  c.shear_rate = gdot;
  double k = 0, tension = 0;
  int samples = 0;
  auto spring = [&](const ParticleState& st, ForceAccumulator& acc) {
    const Eigen::Vector3d r = st.x[1] - st.x[0];
    const double t = k * (r.norm() - d);  // > 0: stretched
    acc.gamma[0] += t * r.normalized();
    acc.gamma[1] -= t * r.normalized();
  };
  for (int step = 0; step < 400; ++step) {
    dem_step(f, s, c, true, spring);
    // explicit spring on massless spheres: stable for k dt / |beta| < 1; relaxes in a few steps
    if (step == 0) k = 0.2 * std::abs(f.held()[0].beta) / c.dt;
    if (step >= 300) tension += k * ((s.x[1] - s.x[0]).norm() - d), ++samples;
  }
  const double fd = 6.0 * std::numbers::pi * mu * Rp * gdot * d / 4.0;
  return tension / samples / fd;
}
}  // namespace

TEST_CASE("ibm: the fluid feels a held pair only with the per-particle hand-back", "[ibm]") {
  // The bond force is the pair's resistance to the flow's strain. With `total` its reaction never
  // reaches the fluid (pair forces cancel in the sum), so the fluid strains through the pair and the
  // bond holds each sphere against its full local slip with the lattice's short-time drag |beta|
  // (16 zeta at R = 2 dx, tau = 1). With `per_particle` the fluid gets the reaction and slows down
  // around the pair, as in Stokes flow. Reference: RPY with its strain coupling (docs/flow.md) holds
  // touching spheres with (1 - A) E r / (relative mobility) = 0.625 E r / (0.75 / zeta), 1.67 times
  // the free-draining tension (A = 5/r^3 - 8/r^5 of Batchelor & Green 1972; relative mobility
  // 2 (1 - 3/(2r) + 1/r^3) / zeta, r in radii); lubrication, which RPY lacks, only adds to it.
  const double total = held_pair_tension_ratio("total");
  const double own = held_pair_tension_ratio("per_particle");
  WARN("held pair along the extensional axis: tension / free-draining tension, total " << total << ", per_particle "
                                                                                         << own << ", RPY 1.67");
  // RPY is a lower bound of the resolved value (lubrication only adds), up to the IBM's own
  // resolution error at Rp = 2 dx (a few per cent on drag): at least 0.9 x 1.67; and of its order.
  CHECK(own > 0.9 * 1.67);  // 2.19 measured
  CHECK(own < 2.0 * 1.67);
  CHECK(total > 2.5 * own);  // 7.43 measured
  // the low-pass of the hand-back (hand_back_fraction, default 0.1) passes the steady force in full
  CHECK(own == Approx(held_pair_tension_ratio("per_particle", 1.0)).epsilon(0.01));
}

TEST_CASE("ibm: the warm-up starts the fluid in the flow around the particles' rigid-body motion", "[ibm]") {
  // Two touching spheres along x through the origin in shear. The rigid-body motion of the warm-up
  // is the rotation gamma-dot/2 about y: v_z = -gamma-dot x / 2 at each centre. Without a warm-up the
  // fluid at their markers is the undisturbed shear (v_z = 0); the first coupled step's forecast (the
  // fluid's velocity at the markers) shows which flow the run starts from.
  const double R = 2, gdot = 265.259, Rp = 1e-6;
  auto forecast_vz = [&](double warmup, nlohmann::json* summary) {
    auto p = ibm_params({{"nx", 24LL}, {"ny", 16LL}, {"nz", 24LL}, {"resolution", R}, {"tau", 1.0},
                         {"boundary", std::string("walls")}, {"initial", std::string("shear")},
                         {"warmup_viscous_times", warmup}, {"aggregate_reynolds_max", 1.0}});
    auto sc = ibm_scene(gdot);
    LbmIbmFlow f(p, sc);
    ParticleState s;
    s.add_sphere({-Rp, 0, 0}, Rp, 1000.0);
    s.add_sphere({Rp, 0, 0}, Rp, 1000.0);
    f.setup(sc, s);
    Clock c;
    c.dt = f.lbm().units().dt;
    f.begin_step(s, c);
    if (summary) f.summary(*summary);
    return f.held()[1].v_ref.z();
  };
  const double rigid = -0.5 * gdot * Rp;
  nlohmann::json j;
  const double warm = forecast_vz(3.0, &j), cold = forecast_vz(0.0, nullptr);
  WARN("v_z at the sphere at x = +Rp: warm-up " << warm << ", none " << cold << ", rigid-body " << rigid << " m/s; "
                                                << j["ibm"]["warmup"].dump());
  CHECK(warm == Approx(rigid).epsilon(0.25));
  CHECK(std::abs(cold) < 0.1 * std::abs(rigid));
  CHECK(j["ibm"]["warmup"]["lattice_steps"].get<long long>() > 100);
  CHECK(j["ibm"]["warmup"]["force_change_last_tenth"].get<double>() < 0.05);
}
