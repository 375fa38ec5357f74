#include "modules/flow/lbm/ibm/lbm_ibm_flow.hpp"

#include "aggflow/error.hpp"
#include "modules/flow/lbm/ibm/perturbation_output.hpp"
#include "modules/flow/lbm/validation.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace aggflow::lbm::ibm {

namespace {
using Clk = std::chrono::steady_clock;
double secs(Clk::time_point a, Clk::time_point b) { return std::chrono::duration<double>(b - a).count(); }
int wrap(int i, int n) {
  i %= n;
  return i < 0 ? i + n : i;
}
}  // namespace

void LbmIbmFlow::declare(ParamDecl& d) {
  LbmFlow::declare(d);
  d.real("marker_spacing", 0.8, "dx", "target distance between neighbouring markers on a shell, in lattice spacings")
      .positive();
  d.string("marker_distribution", "fibonacci", "how markers are spread on a shell: fibonacci (golden spiral, "
                                               "near-uniform), latitude (rings; more anisotropic)")
      .choices({"fibonacci", "latitude"});
  d.real_optional("retraction", "dx", "radius of the surface shell is Rp - retraction (dx): corrects the diffuse "
                                     "interface's hydrodynamic radius; absent: the offset measured at this run's tau "
                                     "(0.36 dx at tau = 1, 0.56 at 0.65, 0.21 at 1.5; docs/ibm.md)")
      .min(-1.0).max(1.5);
  d.integer("inner_layers", 1, "marker shells inside each particle, spaced by marker_spacing, that force the inner "
                               "fluid into solid-body motion")
      .non_negative();
  d.integer("forcing_iterations", 1, "direct-forcing passes per lattice step (1: the momentum exchange of Niu et al. "
                                     "2006; more: multi-direct forcing, tighter no-slip)")
      .min(1);
  d.string("inner_inertia", "fluid", "inner-fluid inertia in the DEM: fluid (alpha = inner fluid mass, capped at the "
                                     "particle's mass), none")
      .choices({"fluid", "none"});
  d.real("lattice_speedup", 1.0, "1", "the lattice fluid runs with kinematic viscosity nu/S and density S rho (same mu): "
                                      "S times fewer lattice steps per strain, particle Reynolds number times S "
                                      "(Stokes flow: only mu matters; docs/ibm.md, measured)")
      .min(1.0);
  d.real("particle_reynolds_max", 0.05, "1", "refuse a lattice particle Reynolds number S gamma-dot Rp^2 / nu above "
                                             "this bound (the Stokes regime)")
      .positive();
  d.real("aggregate_reynolds_max", 0.1, "1", "refuse a lattice Reynolds number S gamma-dot R_agg^2 / nu of the "
                                             "particle cloud (R_agg: largest centre distance from the centroid + Rp) "
                                             "above this bound: the fluid must adapt to the aggregate faster than the shear "
                                             "deforms it (docs/ibm.md)")
      .positive();
  d.string("momentum_correction", "total", "hand the momentum the particles receive through the implicit beta between "
                                           "lattice steps to the fluid at the next step: total (the sum over all particles, "
                                           "shared equally: pair forces cancel, exact linear and angular balance), "
                                           "per_particle (each particle's own: also the bond-force dipoles; makes "
                                           "aggregates jitter, docs/ibm.md), none")
      .choices({"total", "per_particle", "none"});
  d.boolean("fixed", false, "hold every particle at rest (validation: the force and torque on fixed spheres)");
  d.string("ibm_validation", "none", "validation case written to summary.json: sphere_drag (fixed sphere in a "
                                     "periodic array, body force), sphere_torque (fixed sphere in shear), sphere_spin "
                                     "(torque-free sphere in shear), advection (free sphere off the zero plane)")
      .choices({"none", "sphere_drag", "sphere_torque", "sphere_spin", "advection"});
  d.real_optional("ibm_validation_tolerance", "1", "tolerance of the ibm validation case (default per case)").positive();
  d.boolean("perturbation_output", true, "write |v - gamma-dot z e_x| with the fluid fields (every field_interval)");
}

LbmIbmFlow::LbmIbmFlow(const Params& p, const Scene& scene)
    : p_(p), phys_(scene.physics), model_scene_(scene), log_(scene.log) {
  speedup_ = p_.real("lattice_speedup");
  fixed_ = p_.boolean("fixed");
  correction_ = p_.str("momentum_correction");
  correct_ = correction_ != "none";
  iterations_ = static_cast<int>(p_.integer("forcing_iterations"));
  validation_ = p_.str("ibm_validation");
  lbm_ = std::make_unique<LbmFlow>(p_, scene);
}

LbmIbmFlow::~LbmIbmFlow() = default;

void LbmIbmFlow::setup(const Scene& scene, const ParticleState& s) {
  phys_ = scene.physics;
  log_ = scene.log;
  model_scene_ = scene;
  // Stokes flow: only mu enters. The lattice runs with rho' = S rho, nu' = nu / S (mu unchanged).
  model_scene_.physics.fluid_density = phys_.fluid_density * speedup_;
  const double nu_phys = phys_.fluid_viscosity / phys_.fluid_density;
  const double re_p = speedup_ * phys_.shear_rate * phys_.particle_radius * phys_.particle_radius / nu_phys;
  if (re_p > p_.real("particle_reynolds_max"))
    throw NumericalError(fmt::format("lbm_ibm: lattice particle Reynolds number S gamma-dot Rp^2/nu = {:.4g} is above "
                                     "the bound particle_reynolds_max = {:.4g} (flow.particle_reynolds_max); lower "
                                     "flow.lattice_speedup (now {:.4g})",
                                     re_p, p_.real("particle_reynolds_max"), speedup_));
  // the Stokes criterion of the whole particle cloud (an aggregate of 50 is ~10 Rp in radius)
  {
    double ragg = phys_.particle_radius;
    if (s.size() > 1) {
      const Eigen::Vector3d c = s.centroid();
      for (std::size_t i = 0; i < s.size(); ++i) ragg = std::max(ragg, (s.x[i] - c).norm() + s.radius[i]);
    }
    aggregate_radius_ = ragg;
    const double re_a = speedup_ * phys_.shear_rate * ragg * ragg / nu_phys;
    if (re_a > p_.real("aggregate_reynolds_max"))
      throw NumericalError(fmt::format("lbm_ibm: lattice Reynolds number of the particle cloud S gamma-dot R_agg^2/nu = "
                                       "{:.4g} (R_agg = {:.4g} m) is above the bound aggregate_reynolds_max = {:.4g} "
                                       "(flow.aggregate_reynolds_max); lower flow.lattice_speedup (now {:.4g})",
                                       re_a, ragg, p_.real("aggregate_reynolds_max"), speedup_));
  }
  lbm_->setup(model_scene_, s);
  const UnitMap& u = lbm_->units();
  r_lat_ = phys_.particle_radius / u.dx;
  if (r_lat_ < 1.5 && log_) log_->warn("lbm_ibm: Rp = {:.3g} dx: the 3-point kernel needs Rp of a few dx", r_lat_);
  // The interface's radius offset depends on tau (docs/ibm.md, "Retraction and tau"): by default the
  // shell is retracted by the offset measured at this tau; a retraction given in the config is used
  // as it is, with a warning when it leaves the hydrodynamic radius visibly off Rp.
  retraction_ = p_.has("retraction") ? p_.real("retraction") : hydrodynamic_offset_dx(u.tau);
  radius_error_dx_ = hydrodynamic_offset_dx(u.tau) - retraction_;
  if (std::abs(radius_error_dx_) > 0.05 && log_)
    log_->warn("lbm_ibm: at tau = {:.4g} the spheres' hydrodynamic radius is about Rp {:+.2f} dx ({:+.1f} % of Rp; "
               "measured offset {:.3f} dx, flow.retraction {:.3f} dx): drag and torque are off by more than that; "
               "leave flow.retraction out (it then follows tau) or set it to {:.2f} (docs/ibm.md, \"Retraction and tau\")",
               u.tau, radius_error_dx_, 100.0 * radius_error_dx_ / r_lat_, hydrodynamic_offset_dx(u.tau), retraction_,
               hydrodynamic_offset_dx(u.tau));
  shells_ = particle_shells(r_lat_, p_.real("marker_spacing"), retraction_,
                            static_cast<int>(p_.integer("inner_layers")), p_.str("marker_distribution"));
  markers_.clear();
  for (std::size_t i = 0; i < s.size(); ++i)
    for (const auto& sh : shells_)
      for (const auto& o : sh.offsets) {
        Marker m;
        m.particle = static_cast<int>(i);
        m.area = sh.area;
        m.offset = o;
        m.j.setZero();
        m.u.setZero();
        m.force.setZero();
        markers_.push_back(m);
      }
  held_.assign(s.size(), HeldForce{});
  owed_p_.assign(s.size(), Eigen::Vector3d::Zero());
  owed_l_.assign(s.size(), Eigen::Vector3d::Zero());
  // inner fluid (of the lattice's density) moved as a solid body by the inner shells
  const double vol = 4.0 / 3.0 * std::numbers::pi * std::pow(phys_.particle_radius, 3);
  const double mf = model_scene_.physics.fluid_density * vol;
  if (p_.str("inner_inertia") == "fluid" && !s.empty()) {
    inner_mass_ = std::min(mf, s.mass[0]);
    inner_inertia_ = std::min(0.4 * mf * phys_.particle_radius * phys_.particle_radius, s.inertia[0]);
    if (mf > s.mass[0] * (1 + 1e-12) && log_)
      log_->info("lbm_ibm: inner fluid mass {:.4g} kg above the particle mass {:.4g} kg (lattice_speedup {}): alpha "
                 "capped at the particle mass (Stokes limit, docs/ibm.md)",
                 mf, s.mass[0], speedup_);
  }
  field_interval_ = p_.integer("field_interval");
  out_dir_ = scene.out_dir.empty() ? std::filesystem::path(".") : scene.out_dir;
  if (!model_scene_.integrator) throw Error("lbm_ibm: the run's integrator must be built before the flow");
  if (log_)
    log_->info("lbm_ibm: Rp = {:.3g} dx, {} marker shells ({} markers per particle, outer A_M = {:.3g} dx^2), "
               "lattice_speedup {}, lattice Re_p = {:.3g}, {} DEM steps per lattice step",
               r_lat_, shells_.size(), s.empty() ? 0 : markers_.size() / s.size(), shells_[0].area, speedup_, re_p,
               u.substeps);
}

namespace {
/// Visit the nodes of a marker's 3x3x3 Roma stencil with non-zero weight: f(cell, w). Periodic in x
/// and y (and z for a periodic box); next to a z wall the part of the stencil beyond it is dropped.
template <class M, class F>
inline void for_each_stencil_node(const M& m, const Grid& g, bool periodic_z, F&& f) {
  for (int c = 0; c < 3; ++c) {
    int z = m.sz.first + c;
    if (periodic_z) z = wrap(z, g.nz);
    else if (z < 0 || z >= g.nz) continue;
    for (int b = 0; b < 3; ++b) {
      const int y = wrap(m.sy.first + b, g.ny);
      for (int a = 0; a < 3; ++a) {
        const double w = m.sx.w[a] * m.sy.w[b] * m.sz.w[c];
        if (w == 0.0) continue;
        f(g.index(wrap(m.sx.first + a, g.nx), y, z), w);
      }
    }
  }
}
}  // namespace

void LbmIbmFlow::gather_node_moments() {
  const LatticeSolver& sol = lbm_->solver();
  const Grid& g = sol.grid();
  const bool periodic_z = sol.spec().boundary.kind == Boundary::Periodic;
  if (node_stamp_.size() != g.cells()) {
    node_stamp_.assign(g.cells(), 0);
    node_slot_.assign(g.cells(), 0);
    node_epoch_ = 0;
  }
  if (++node_epoch_ == 0) {  // wrapped after 2^32 lattice steps: clear the stamps once
    std::fill(node_stamp_.begin(), node_stamp_.end(), 0u);
    node_epoch_ = 1;
  }
  // 1. the distinct cells under all stencils, in first-visit order (serial: cheap, 27 per marker)
  prev_cells_.swap(node_cells_);
  node_cells_.clear();
  for (const auto& m : markers_)
    for_each_stencil_node(m, g, periodic_z, [&](std::size_t cell, double) {
      if (node_stamp_[cell] == node_epoch_) return;
      node_stamp_[cell] = node_epoch_;
      node_slot_[cell] = static_cast<std::uint32_t>(node_cells_.size());
      node_cells_.push_back(cell);
    });
  // 2. their moments, each once
  node_moments_.resize(node_cells_.size());
  const long long nc = static_cast<long long>(node_cells_.size());
#pragma omp parallel for schedule(static) num_threads(std::max(1, model_scene_.threads))
  for (long long k = 0; k < nc; ++k) {
    const std::size_t cell = node_cells_[k];
    // bare momentum j = rho u - F/2 (node() adds half of the force the cell holds now: the force
    // field of the previous step, which couple() clears only after the interpolation)
    double r;
    std::array<double, 3> uc;
    sol.node(cell, r, uc);
    const auto fc = sol.cell_force(cell);
    node_moments_[k] = {r, r * uc[0] - 0.5 * fc[0], r * uc[1] - 0.5 * fc[1], r * uc[2] - 0.5 * fc[2]};
  }
}

void LbmIbmFlow::interpolate_moments(Marker& m) const {
  const LatticeSolver& sol = lbm_->solver();
  double rho = 0, wsum = 0;
  Eigen::Vector3d j = Eigen::Vector3d::Zero();
  for_each_stencil_node(m, sol.grid(), sol.spec().boundary.kind == Boundary::Periodic, [&](std::size_t cell, double w) {
    const auto& q = node_moments_[node_slot_[cell]];  // gathered by gather_node_moments() this step
    rho += w * q[0];
    j += w * Eigen::Vector3d(q[1], q[2], q[3]);
    wsum += w;
  });
  m.rho = wsum > 0 ? rho / wsum : 1.0;
  m.j = wsum > 0 ? Eigen::Vector3d(j / wsum) : Eigen::Vector3d::Zero();
}

Eigen::Vector3d LbmIbmFlow::interpolate_field(const Marker& m, const double* F) const {
  const LatticeSolver& sol = lbm_->solver();
  const std::size_t n = sol.grid().cells();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  double wsum = 0;
  for_each_stencil_node(m, sol.grid(), sol.spec().boundary.kind == Boundary::Periodic, [&](std::size_t cell, double w) {
    r += w * Eigen::Vector3d(F[cell], F[n + cell], F[2 * n + cell]);
    wsum += w;
  });
  return wsum > 0 ? Eigen::Vector3d(r / wsum) : r;
}

void LbmIbmFlow::spread(const Marker& m, const Eigen::Vector3d& f, double* F) const {
  const LatticeSolver& sol = lbm_->solver();
  const std::size_t n = sol.grid().cells();
  for_each_stencil_node(m, sol.grid(), sol.spec().boundary.kind == Boundary::Periodic, [&](std::size_t cell, double w) {
    F[cell] += w * f.x();
    F[n + cell] += w * f.y();
    F[2 * n + cell] += w * f.z();
  });
}

void LbmIbmFlow::couple(const ParticleState& s) {
  LatticeSolver& sol = lbm_->solver();
  const Grid& g = sol.grid();
  const UnitMap& u = lbm_->units();
  const std::size_t ncell = g.cells();
  double* F = sol.force_field();
  const auto gu = sol.uniform_force();
  const Eigen::Vector3d half_ext(0.5 * gu[0], 0.5 * gu[1], 0.5 * gu[2]);
  const std::size_t np = s.size();
  // 1. interpolation
  std::vector<Eigen::Vector3d> cl(np);
  for (std::size_t p = 0; p < np; ++p)
    cl[p] = s.x[p] / u.dx + Eigen::Vector3d(0.5 * g.nx - 0.5, 0.5 * g.ny - 0.5, 0.5 * g.nz - 0.5);
  const long long nm = static_cast<long long>(markers_.size());
#pragma omp parallel for schedule(static) num_threads(std::max(1, model_scene_.threads))
  for (long long k = 0; k < nm; ++k) {
    Marker& m = markers_[k];
    const Eigen::Vector3d pos = cl[m.particle] + m.offset;
    m.sx = roma_stencil(pos.x());
    m.sy = roma_stencil(pos.y());
    m.sz = roma_stencil(pos.z());
  }
  gather_node_moments();
#pragma omp parallel for schedule(static) num_threads(std::max(1, model_scene_.threads))
  for (long long k = 0; k < nm; ++k) {
    Marker& m = markers_[k];
    interpolate_moments(m);
    m.j += half_ext;  // the uniform body force's half step acts on the velocity of this collision
  }
  // The IBM's own field, rebuilt every lattice step. Only spread() writes it, and only under the
  // stencils, so after a full clear once only last step's stencil cells need zeroing (a full
  // clear of 3 doubles per node was a third of the IBM's cost in the study's box).
  if (!field_cleared_) {
    std::fill(F, F + 3 * ncell, 0.0);
    field_cleared_ = true;
  } else {
    for (const std::size_t c : prev_cells_) F[c] = F[ncell + c] = F[2 * ncell + c] = 0.0;
  }
  // The reaction -sum F_M is linear in the particle's velocity (u_M = v + omega x r_M):
  //   F(v, omega) = beta v + G,  T(v, omega) = beta_rot omega + G_rot   (isotropic parts; docs/ibm.md).
  // Predict the particle's mean velocity over the coming DEM sub-steps from that linear form and the
  // forces already in the accumulator, and force the fluid towards it: the fluid then sees the motion
  // the particle will have (no lag between the two, stable for any density ratio).
  const double fconv = u.force_to_si(1.0);                 // lattice force -> N
  const double bconv = u.rho * u.dx * u.dx * u.dx / u.dt;  // lattice beta -> kg/s
  std::vector<double> bp(np, 0.0), br(np, 0.0), asum(np, 0.0), ar2(np, 0.0);
  std::vector<Eigen::Vector3d> G(np, Eigen::Vector3d::Zero()), Gr(np, Eigen::Vector3d::Zero());
  for (const auto& m : markers_) {
    // reaction of this marker at v = 0, omega = 0: +2 A j (the rest is beta v, beta_rot omega)
    G[m.particle] += 2.0 * m.area * m.j;
    Gr[m.particle] += m.offset.cross(2.0 * m.area * m.j);
    bp[m.particle] -= 2.0 * m.area * m.rho;
    br[m.particle] -= 2.0 * m.area * m.rho * (2.0 / 3.0) * m.offset.squaredNorm();
    asum[m.particle] += m.area;
    ar2[m.particle] += m.area * m.offset.squaredNorm();
  }
  const long long sub = std::max<long long>(1, u.substeps);
  const double dt_dem = u.dt / static_cast<double>(sub);
  std::vector<Eigen::Vector3d> vl(np), wl(np), vstar(np), wstar(np);
  for (std::size_t p = 0; p < np; ++p) {
    if (fixed_) {
      vstar[p].setZero();
      wstar[p].setZero();
    } else {
      const double beta = bp[p] * bconv, beta_rot = br[p] * bconv * u.dx * u.dx;
      // Only the particle's inertia and the hydrodynamic linear form enter the prediction: the pair
      // forces of the first sub-step are stiff and change within nanoseconds (Born wall), so holding
      // them over a lattice step would force the fluid with a velocity the particle has only briefly
      // (and drive bonded pairs apart). What the particle does differently over the sub-steps is
      // handed to the fluid at the next lattice step (momentum_correction). The forecast is the
      // integrator's own (docs/ibm.md, "Coupling order").
      const Integrator& integ = *model_scene_.integrator;
      vstar[p] = integ.mean_velocity(s.mass[p] - inner_mass_, s.v[p], G[p] * fconv, beta, dt_dem, sub);
      wstar[p] = integ.mean_velocity(s.inertia[p] - inner_inertia_, s.omega[p], Gr[p] * fconv * u.dx, beta_rot, dt_dem, sub);
    }
    vl[p] = vstar[p] * (u.dt / u.dx);
    wl[p] = wstar[p] * u.dt;
  }
#pragma omp parallel for schedule(static) num_threads(std::max(1, model_scene_.threads))
  for (long long k = 0; k < nm; ++k) {
    Marker& m = markers_[k];
    m.u = vl[m.particle] + wl[m.particle].cross(m.offset);
    // 2. momentum exchange of a full-way bounce-back: sum_i [f(-c_i) - f(c_i) + 2 w_i rho (c_i.u)/c_s^2] c_i
    m.force = 2.0 * m.area * (m.rho * m.u - m.j);
  }
  // 3. spread (serial: stencils of neighbouring particles overlap)
  for (const auto& m : markers_) spread(m, m.force, F);
  // further direct-forcing passes: correct the remaining slip at the markers
  for (int it = 1; it < iterations_; ++it) {
    std::vector<Eigen::Vector3d> dF(markers_.size());
#pragma omp parallel for schedule(static) num_threads(std::max(1, model_scene_.threads))
    for (long long k = 0; k < nm; ++k) {
      const Marker& m = markers_[k];
      const Eigen::Vector3d uf = (m.j + 0.5 * interpolate_field(m, F)) / m.rho;
      dF[k] = 2.0 * m.area * m.rho * (m.u - uf);
    }
    for (std::size_t k = 0; k < markers_.size(); ++k) {
      markers_[k].force += dF[k];
      spread(markers_[k], dF[k], F);
    }
  }
  // slip diagnostic (after the last pass)
  if (markers_.size() && lattice_steps_ % 50 == 0) {  // sampled every 50 lattice steps
    max_marker_slip_ = 0;
    for (const auto& m : markers_) {
      const Eigen::Vector3d uf = (m.j + 0.5 * interpolate_field(m, F)) / m.rho;
      max_marker_slip_ = std::max(max_marker_slip_, (uf - m.u).norm());
    }
  }
  // reactions
  std::vector<Eigen::Vector3d> Fp(np, Eigen::Vector3d::Zero()), Tp(np, Eigen::Vector3d::Zero());
  for (const auto& m : markers_) {
    Fp[m.particle] -= m.force;
    Tp[m.particle] -= m.offset.cross(m.force);
  }
  if (correction_ == "total" && np > 1 && !fixed_) {
    // the sum over the particles (internal pair forces cancel), shared equally; the angular part about
    // the origin: sum (L_i + x_i x E_i) = N (x_c x E/N) + N L'  =>  L' = (L_tot - x_c x E_tot) / N
    Eigen::Vector3d Et = Eigen::Vector3d::Zero(), Lt = Eigen::Vector3d::Zero(), xc = Eigen::Vector3d::Zero();
    for (std::size_t p = 0; p < np; ++p) {
      Et += owed_p_[p];
      Lt += owed_l_[p] + s.x[p].cross(owed_p_[p]);
      xc += s.x[p];
    }
    xc /= static_cast<double>(np);
    const Eigen::Vector3d e = Et / static_cast<double>(np), l = (Lt - xc.cross(Et)) / static_cast<double>(np);
    for (std::size_t p = 0; p < np; ++p) {
      owed_p_[p] = e;
      owed_l_[p] = l + (xc - s.x[p]).cross(e);  // so that x_p x e + owed_l_[p] sums to Lt
    }
  }
  for (std::size_t p = 0; p < np; ++p) {
    HeldForce& h = held_[p];
    h.v_ref = vstar[p];
    h.omega_ref = wstar[p];
    h.force = Fp[p] * fconv;
    h.torque = Tp[p] * fconv * u.dx;
    if (fixed_) {
      // pinned: a stiff drag towards rest, no other force (the measured reaction is kept in h.force)
      h.alpha = h.alpha_rot = 0;
      h.beta = -1e12 * std::max(s.mass[p], 1e-30) / std::max(model_scene_.dt, 1e-30);
      h.beta_rot = -1e12 * std::max(s.inertia[p], 1e-30) / std::max(model_scene_.dt, 1e-30);
      h.gamma.setZero();
      h.gamma_rot.setZero();
      continue;
    }
    h.beta = bp[p] * bconv;
    h.beta_rot = br[p] * bconv * u.dx * u.dx;
    h.gamma = h.force - h.beta * h.v_ref;
    h.gamma_rot = h.torque - h.beta_rot * h.omega_ref;
    h.alpha = inner_mass_;
    h.alpha_rot = inner_inertia_;
    // hand the momentum given to the particle through beta since the last lattice step to the fluid
    const Eigen::Vector3d E = owed_p_[p] * (u.dt / (u.rho * std::pow(u.dx, 4)));  // lattice momentum
    const Eigen::Vector3d L = owed_l_[p] * (u.dt / (u.rho * std::pow(u.dx, 5)));  // lattice angular momentum
    owed_p_[p].setZero();
    owed_l_[p].setZero();
    if (E.squaredNorm() == 0.0 && L.squaredNorm() == 0.0) continue;
    // a uniform force for the momentum, a rigid rotation about the markers' area centroid for the
    // angular momentum (no net force: the linear balance stays exact)
    Eigen::Vector3d rc = Eigen::Vector3d::Zero();
    for (const auto& m : markers_)
      if (m.particle == static_cast<int>(p)) rc += m.area * m.offset;
    rc /= asum[p];
    for (const auto& m : markers_) {
      if (m.particle != static_cast<int>(p)) continue;
      const Eigen::Vector3d f = -E * (m.area / asum[p]) - (1.5 * m.area / ar2[p]) * L.cross(m.offset - rc);
      spread(m, f, F);
    }
  }
  have_held_ = true;
}

void LbmIbmFlow::begin_step(const ParticleState& s, const Clock& c) {
  const auto t_in = Clk::now();
  if (have_exit_) {
    t_dem_ += secs(last_exit_, t_in);
    ++dem_intervals_;
  }
  if (held_.size() != s.size()) throw NumericalError("lbm_ibm: the number of particles changed after setup");
  const bool lattice_step = lbm_->lattice_step_due();
  if (lattice_step) {
    couple(s);
    ++lattice_steps_;
  }
  const auto t_mid = Clk::now();
  lbm_->begin_step(s, c);
  const auto t_after = Clk::now();
  if (lattice_step) {
    t_ibm_ += secs(t_in, t_mid);
    t_lattice_ += secs(t_mid, t_after);
    if (pert_ && field_interval_ > 0 && lbm_->solver().steps() % field_interval_ == 0)
      pert_->write(lbm_->solver(), lbm_->solver().steps(), lbm_->lattice_time());
  }
  last_x_ = s.x;
  last_v_ = s.v;
  last_w_ = s.omega;
  last_exit_ = Clk::now();
  have_exit_ = true;
}

void LbmIbmFlow::add_forces(const ParticleState& s, ForceAccumulator& acc, const Clock&) const {
  // The reaction of the current lattice interval, held over its DEM sub-steps (begin_step).
  for (std::size_t p = 0; p < s.size() && p < held_.size(); ++p) {
    const HeldForce& h = held_[p];
    acc.alpha[p] += h.alpha;
    acc.beta[p] += h.beta;
    acc.gamma[p] += h.gamma;
    acc.alpha_rot[p] += h.alpha_rot;
    acc.beta_rot[p] += h.beta_rot;
    acc.gamma_rot[p] += h.gamma_rot;
  }
}

void LbmIbmFlow::end_step(const ParticleState& s, const Clock& c) {
  // Momentum the integrator gave the particles through beta during the step (v changed from v_ref),
  // owed to the fluid at the next lattice step.
  if (!have_held_ || fixed_ || !correct_) return;
  for (std::size_t p = 0; p < s.size(); ++p) {
    owed_p_[p] += held_[p].beta * (s.v[p] - held_[p].v_ref) * c.dt;
    owed_l_[p] += held_[p].beta_rot * (s.omega[p] - held_[p].omega_ref) * c.dt;
  }
}

namespace {
std::vector<double> held_to_vector(const std::vector<HeldForce>& held) {
  std::vector<double> v;
  for (const auto& h : held) {
    for (double x : {h.alpha, h.beta, h.alpha_rot, h.beta_rot}) v.push_back(x);
    for (const auto* w : {&h.gamma, &h.gamma_rot, &h.force, &h.torque, &h.v_ref, &h.omega_ref})
      for (int a = 0; a < 3; ++a) v.push_back((*w)[a]);
  }
  return v;
}
constexpr std::size_t kHeldDoubles = 4 + 6 * 3;
}  // namespace

void LbmIbmFlow::save(const StateArchive::Scope& a) const {
  lbm_->save(a.scope("lbm"));
  a.put("held", held_to_vector(held_));
  a.put("owed_momentum", owed_p_);
  a.put("owed_angular_momentum", owed_l_);
  a.put("diagnostics", std::vector<double>{have_held_ ? 1.0 : 0.0, static_cast<double>(lattice_steps_), max_marker_slip_});
  // wall clock: kept for the summary's cost split, not part of the physics
  a.put("timing", std::vector<double>{t_lattice_, t_ibm_, t_dem_, static_cast<double>(dem_intervals_)});
  std::vector<double> force(3 * markers_.size());
  for (std::size_t k = 0; k < markers_.size(); ++k)
    for (int d = 0; d < 3; ++d) force[3 * k + d] = markers_[k].force[d];
  a.put("marker_force", force);
  a.put("last_x", last_x_);
  a.put("last_v", last_v_);
  a.put("last_omega", last_w_);
  if (pert_) pert_->index().save(a.scope("perturbation"));
}

void LbmIbmFlow::restore(const StateArchive::Scope& a) {
  const std::size_t np = held_.size();
  const auto& h = a.doubles("held", kHeldDoubles * np);
  auto owed_p = a.vectors("owed_momentum", np), owed_l = a.vectors("owed_angular_momentum", np);
  const auto& d = a.doubles("diagnostics", 3);
  const auto& t = a.doubles("timing", 4);
  const auto& mf = a.doubles("marker_force", 3 * markers_.size());
  lbm_->restore(a.scope("lbm"));
  for (std::size_t p = 0; p < np; ++p) {
    const double* v = h.data() + kHeldDoubles * p;
    HeldForce& x = held_[p];
    x.alpha = v[0], x.beta = v[1], x.alpha_rot = v[2], x.beta_rot = v[3];
    std::size_t k = 4;
    for (auto* w : {&x.gamma, &x.gamma_rot, &x.force, &x.torque, &x.v_ref, &x.omega_ref})
      for (int c = 0; c < 3; ++c) (*w)[c] = v[k++];
  }
  owed_p_ = std::move(owed_p);
  owed_l_ = std::move(owed_l);
  have_held_ = d[0] != 0.0;
  lattice_steps_ = static_cast<long long>(d[1]);
  max_marker_slip_ = d[2];
  t_lattice_ = t[0], t_ibm_ = t[1], t_dem_ = t[2];
  dem_intervals_ = static_cast<long long>(t[3]);
  for (std::size_t k = 0; k < markers_.size(); ++k) markers_[k].force = {mf[3 * k], mf[3 * k + 1], mf[3 * k + 2]};
  last_x_ = a.vectors("last_x");
  last_v_ = a.vectors("last_v");
  last_w_ = a.vectors("last_omega");
  // The force field is restored with the lattice; clear it in full at the next lattice step (the
  // stencil cells of the last step are not saved).
  field_cleared_ = false;
  if (pert_index_wanted()) saved_perturbation_ = FrameIndex::load(a.scope("perturbation"));
}

std::vector<std::string> LbmIbmFlow::files() const {
  auto f = lbm_->files();
  if (pert_index_wanted()) {
    const std::string name = p_.str("field_file") + "-perturbation";
    f.push_back(name + ".h5");
    f.push_back(name + ".xdmf");
  }
  return f;
}

void LbmIbmFlow::open_files(bool resume) {
  lbm_->open_files(resume);
  if (!pert_index_wanted()) return;
  const Grid& g = lbm_->solver().grid();
  const Region r = field_region(p_, g);
  pert_ = std::make_unique<PerturbationWriter>(out_dir_, p_.str("field_file") + "-perturbation", r, g, lbm_->units(),
                                               phys_.shear_rate, 2.0 * phys_.shear_rate * phys_.particle_radius,
                                               resume ? &saved_perturbation_ : nullptr);
  if (!resume) pert_->write(lbm_->solver(), 0, 0.0);
}

Eigen::Vector3d LbmIbmFlow::undisturbed_velocity(const Eigen::Vector3d& x) const {
  return {phys_.shear_rate * x.z(), 0.0, 0.0};
}

double LbmIbmFlow::drag_coefficient(double r) const {
  // the Stokes drag: a lower bound of the implicit coupling coefficient (stability bounds only)
  return 6.0 * std::numbers::pi * phys_.fluid_viscosity * r;
}

Eigen::Vector3d LbmIbmFlow::owed_momentum() const {
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  for (const auto& o : owed_p_) e += o;
  return e;
}

Eigen::Vector3d LbmIbmFlow::fluid_momentum() const {
  const LatticeSolver& sol = lbm_->solver();
  const std::size_t n = sol.grid().cells();
  Eigen::Vector3d j = Eigen::Vector3d::Zero();
  for (std::size_t cell = 0; cell < n; ++cell)
    for (int i = 0; i < kQ; ++i) {
      const double f = sol.population(i, cell);
      j += f * Eigen::Vector3d(kCx[i], kCy[i], kCz[i]);
    }
  const UnitMap& u = lbm_->units();
  return j * (u.rho * std::pow(u.dx, 4) / u.dt);
}

Eigen::Vector3d LbmIbmFlow::mean_fluid_velocity() const {
  const LatticeSolver& sol = lbm_->solver();
  const std::size_t n = sol.grid().cells();
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (std::size_t cell = 0; cell < n; ++cell) {
    double rho;
    std::array<double, 3> v;
    sol.node(cell, rho, v);
    m += Eigen::Vector3d(v[0], v[1], v[2]);
  }
  const UnitMap& u = lbm_->units();
  return m / static_cast<double>(n) * (u.dx / u.dt);
}

// ---------------------------------------------------------------- reference values

double hydrodynamic_offset_dx(double tau) {
  // tools/lbm_work_precision.py --part coupled --retractions 0 --taus 0.65,0.8,1.0,1.5 (mean over R = 3..8)
  // At tau = 1 the table holds 0.36, the value calibrated first (docs/ibm.md; measured 0.361-0.367).
  static constexpr std::array<std::array<double, 2>, 4> kTable{{{0.65, 0.563}, {0.8, 0.457}, {1.0, 0.36}, {1.5, 0.207}}};
  if (tau <= kTable.front()[0]) return kTable.front()[1];
  if (tau >= kTable.back()[0]) return kTable.back()[1];
  for (std::size_t k = 1; k < kTable.size(); ++k)
    if (tau <= kTable[k][0]) {
      const double w = (tau - kTable[k - 1][0]) / (kTable[k][0] - kTable[k - 1][0]);
      return (1.0 - w) * kTable[k - 1][1] + w * kTable[k][1];
    }
  return kTable.back()[1];
}

double sangani_acrivos_K(double chi) {
  const double phi = std::numbers::pi / 6.0 * chi * chi * chi;
  const double c = std::cbrt(phi);
  const double inv = 1.0 - 1.7601 * c + phi - 1.5593 * phi * phi + 3.9799 * std::pow(phi, 8.0 / 3.0) -
                     3.0734 * std::pow(phi, 10.0 / 3.0);
  return 1.0 / inv;
}

double sangani_acrivos_reference(double chi) {
  if (std::abs(chi - 0.125) < 1e-9) return 1.2140;
  if (std::abs(chi - 0.25) < 1e-9) return 1.5304;
  if (std::abs(chi - 0.5) < 1e-9) return 2.8420;
  return sangani_acrivos_K(chi);
}

double hydrodynamic_radius(double F, double mu, double U, double L, double R_guess) {
  auto f = [&](double R) { return 6.0 * std::numbers::pi * mu * R * U * sangani_acrivos_K(2.0 * R / L) - F; };
  double lo = 0.3 * R_guess, hi = std::min(2.0 * R_guess, 0.6 * L);
  if (f(lo) * f(hi) > 0) return std::nan("");
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (f(lo) * f(mid) <= 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

nlohmann::json LbmIbmFlow::validation_result() const {
  if (validation_ == "none" || held_.empty()) return nullptr;
  auto tol = [&](double def) { return p_.has("ibm_validation_tolerance") ? p_.real("ibm_validation_tolerance") : def; };
  const double mu = phys_.fluid_viscosity, R = phys_.particle_radius, gd = phys_.shear_rate;
  const UnitMap& u = lbm_->units();
  if (validation_ == "sphere_drag") {
    const Grid& g = lbm_->solver().grid();
    const double L = g.nx * u.dx;
    const double U = mean_fluid_velocity().x();
    const double Fx = held_[0].force.x();
    const double K = Fx / (6.0 * std::numbers::pi * mu * R * U);
    const double chi = 2.0 * R / L;
    const double ref = sangani_acrivos_reference(chi);
    auto b = validation_block("sphere_drag", "drag factor K = F / (6 pi mu R U), periodic simple cubic array", K, ref,
                              std::abs(K - ref) / ref, tol(0.1));
    const double Rh = hydrodynamic_radius(Fx, mu, U, L, R);
    b["chi"] = chi;
    b["radius_dx"] = R / u.dx;
    b["hydrodynamic_radius_m"] = Rh;
    b["hydrodynamic_radius_offset_dx"] = (Rh - R) / u.dx;
    b["mean_velocity_m_s"] = U;
    b["force_N"] = Fx;
    return b;
  }
  if (validation_ == "sphere_torque") {
    const double ref = 8.0 * std::numbers::pi * mu * R * R * R * 0.5 * gd;
    const double T = held_[0].torque.y();
    return validation_block("sphere_torque", "torque T_y on a fixed sphere in shear (N m), ref 8 pi mu R^3 gamma-dot/2", T,
                            ref, std::abs(T - ref) / ref, tol(0.1));
  }
  if (validation_ == "sphere_spin") {
    const double ref = 0.5 * gd;
    const double w = last_w_.empty() ? 0.0 : last_w_[0].y();
    return validation_block("sphere_spin", "spin omega_y of a torque-free sphere in shear (1/s), ref gamma-dot/2", w, ref,
                            std::abs(w - ref) / ref, tol(0.05));
  }
  if (validation_ == "advection") {
    const double ref = last_x_.empty() ? 0.0 : gd * last_x_[0].z();
    const double v = last_v_.empty() ? 0.0 : last_v_[0].x();
    return validation_block("advection", "v_x of a free sphere off the zero plane (m/s), ref gamma-dot z_c", v, ref,
                            std::abs(v - ref) / std::abs(ref), tol(0.05));
  }
  return nullptr;
}

void LbmIbmFlow::summary(nlohmann::json& j) const {
  lbm_->summary(j);
  nlohmann::json b;
  const UnitMap& u = lbm_->units();
  const double nu_phys = phys_.fluid_viscosity / phys_.fluid_density;
  b["kernel"] = "roma_3point";
  b["coupling"] = "niu2006_momentum_exchange";
  b["radius_dx"] = r_lat_;
  b["shells"] = nlohmann::json::array();
  for (const auto& s : shells_)
    b["shells"].push_back({{"radius_dx", s.radius}, {"markers", s.offsets.size()}, {"area_dx2", s.area}});
  b["markers_total"] = markers_.size();
  b["forcing_iterations"] = iterations_;
  b["retraction_dx"] = retraction_;
  b["retraction_source"] = p_.has("retraction") ? "flow.retraction" : "measured offset at this tau";
  b["expected_radius_error_dx"] = radius_error_dx_;  // expected R_h - Rp at this tau (docs/ibm.md)
  b["lattice_speedup"] = speedup_;
  b["fixed"] = fixed_;
  b["inner_mass_kg"] = inner_mass_;
  b["inner_inertia_kg_m2"] = inner_inertia_;
  b["max_marker_slip_lattice"] = max_marker_slip_;
  // dimensionless numbers of the run
  b["dimensionless"] = {
      {"particle_reynolds_physical", phys_.shear_rate * phys_.particle_radius * phys_.particle_radius / nu_phys},
      {"particle_reynolds_lattice", u.particle_reynolds},
      {"mach", u.mach},
      {"tau", u.tau},
      {"substeps_per_lattice_step", u.substeps},
      {"shear_rate_lattice", u.shear_rate_lat},
      {"radius_dx", r_lat_},
      {"aggregate_radius_m", aggregate_radius_},
      {"aggregate_reynolds_lattice", speedup_ * phys_.shear_rate * aggregate_radius_ * aggregate_radius_ / nu_phys},
  };
  b["timing_s"] = {{"lattice", t_lattice_}, {"ibm", t_ibm_}, {"dem", t_dem_}, {"lattice_steps", lattice_steps_},
                   {"dem_steps", dem_intervals_ + (have_exit_ ? 1 : 0)}};
  if (lattice_steps_ > 0)
    b["cost_per_lattice_step_s"] = {{"lattice", t_lattice_ / lattice_steps_},
                                    {"ibm", t_ibm_ / lattice_steps_},
                                    {"dem", t_dem_ / lattice_steps_}};
  nlohmann::json pf = nlohmann::json::array();
  for (const auto& h : held_)
    pf.push_back({{"force_N", {h.force.x(), h.force.y(), h.force.z()}},
                  {"torque_N_m", {h.torque.x(), h.torque.y(), h.torque.z()}}});
  if (held_.size() <= 8) b["particles"] = pf;
  b["perturbation_frames"] = pert_ ? pert_->frames() : 0;
  j["ibm"] = b;
  if (validation_ != "none") j["validation"] = validation_result();
}

void LbmIbmFlow::finish() { lbm_->finish(); }

}  // namespace aggflow::lbm::ibm
