#include "modules/flow/lbm/ibm/lbm_ibm_flow.hpp"

#include "aggflow/error.hpp"
#include "modules/capabilities/velocity_forecast.hpp"
#include "modules/flow/lbm/ibm/perturbation_output.hpp"
#include "modules/flow/lbm/ibm/validation_cases.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

namespace aggflow::lbm::ibm {

namespace {
using Clk = std::chrono::steady_clock;
double secs(Clk::time_point a, Clk::time_point b) { return std::chrono::duration<double>(b - a).count(); }
/// CPU seconds of this process (all its threads): the IBM's own work, not inflated when ranks share cores.
double cpu_now() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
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
  d.string("momentum_correction", "per_particle", "hand the momentum the particles receive through the implicit beta "
                                                  "between lattice steps to the fluid: per_particle (each particle's "
                                                  "own, so the fluid feels the bond forces: the aggregate's rigidity), "
                                                  "total (the sum over all particles, shared equally: pair forces "
                                                  "cancel, the fluid strains through an aggregate; docs/ibm.md), none")
      .choices({"total", "per_particle", "none"});
  d.real("warmup_viscous_times", 0.0, "1", "before the first DEM step, run the lattice with the particles held in the "
                                           "rigid-body motion of the undisturbed shear about their centroid "
                                           "(translation u(x_c), rotation gamma-dot/2) for this many viscous times "
                                           "R_agg^2/nu, so that the run starts from the quasi-steady flow around the "
                                           "aggregate instead of an impulsive start (docs/ibm.md, \"Start-up\"); 0: none")
      .non_negative();
  d.real("hand_back_fraction", 0.1, "1", "fraction of the owed momentum handed to the fluid at each lattice step, the "
                                         "rest kept owed: below 1 a low-pass that damps the bond forces' jitter at the "
                                         "lattice step while passing their steady part in full (docs/ibm.md)")
      .positive().max(1.0);
  d.real("slab_marker_cost", 30.0, "1", "under mpirun without flow.slab_rows: the slabs are sized so that every rank "
                                        "gets about the same lattice nodes plus this many node updates per marker it "
                                        "works on (a stencil row in its slab, or its particle's centre there), at the "
                                        "start (summary.json "
                                        "ibm.marker_cost_nodes_measured gives a run's own value; docs/ibm.md, \"Slabs "
                                        "sized by the markers\"); 0: equal rows")
      .non_negative();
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
  hand_back_fraction_ = p_.real("hand_back_fraction");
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
    double cloud_radius = phys_.particle_radius;
    if (s.size() > 1) {
      const Eigen::Vector3d c = s.centroid();
      for (std::size_t i = 0; i < s.size(); ++i) cloud_radius = std::max(cloud_radius, (s.x[i] - c).norm() + s.radius[i]);
    }
    aggregate_radius_ = cloud_radius;
    const double re_a = speedup_ * phys_.shear_rate * cloud_radius * cloud_radius / nu_phys;
    if (re_a > p_.real("aggregate_reynolds_max"))
      throw NumericalError(fmt::format("lbm_ibm: lattice Reynolds number of the particle cloud S gamma-dot R_agg^2/nu = "
                                       "{:.4g} (R_agg = {:.4g} m) is above the bound aggregate_reynolds_max = {:.4g} "
                                       "(flow.aggregate_reynolds_max); lower flow.lattice_speedup (now {:.4g})",
                                       re_a, cloud_radius, p_.real("aggregate_reynolds_max"), speedup_));
  }
  // Split over ranks: the slabs are sized by the lattice nodes and the markers of the particles as
  // they start (docs/ibm.md, "Slabs sized by the markers").
  if (const double cost = p_.real("slab_marker_cost"); cost > 0.0 && scene.comm && scene.comm->size() > 1)
    lbm_->set_slab_work([this, &s, cost](const UnitMap& u, const Grid& g) { return slab_cost(s, u, g, cost); });
  lbm_->setup(model_scene_, s);
  lbm_->set_slab_work(nullptr);
  const UnitMap& units = lbm_->units();
  domain_ = stencil_domain(lbm_->solver());
  // Every sphere starts inside the box (centred on the origin): an aggregate larger than the lattice
  // would overlap its periodic images or cross the walls (bad input, exit 2).
  const auto& grid = lbm_->solver().grid();
  for (std::size_t i = 0; i < s.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const int n = a == 0 ? grid.nx : a == 1 ? grid.ny : grid.nz;
      if (std::abs(s.x[i][a]) + s.radius[i] > 0.5 * n * units.dx)
        throw ConfigError(p_.item("domain_rp")->mark.str(),
                          fmt::format("lbm_ibm: the aggregate does not fit the lattice box: sphere {} reaches {:.4g} m "
                                      "along {}, the box spans +-{:.4g} m ({} nodes of {:.4g} m: flow.resolution or "
                                      "flow.dx_m); enlarge flow.domain_rp or flow.n{}",
                                      i, std::abs(s.x[i][a]) + s.radius[i], "xyz"[a], 0.5 * n * units.dx, n, units.dx,
                                      "xyz"[a]));
    }
  r_lat_ = phys_.particle_radius / units.dx;
  if (r_lat_ < 1.5 && log_) log_->warn("lbm_ibm: Rp = {:.3g} dx: the 3-point kernel needs Rp of a few dx", r_lat_);
  // The interface's radius offset depends on tau (docs/ibm.md, "Retraction and tau"): by default the
  // shell is retracted by the offset measured at this tau; a retraction given in the config is used
  // as it is, with a warning when it leaves the hydrodynamic radius visibly off Rp.
  retraction_ = retraction_at(units.tau);
  radius_error_dx_ = hydrodynamic_offset_dx(units.tau) - retraction_;
  if (std::abs(radius_error_dx_) > 0.05 && log_)
    log_->warn("lbm_ibm: at tau = {:.4g} the spheres' hydrodynamic radius is about Rp {:+.2f} dx ({:+.1f} % of Rp; "
               "measured offset {:.3f} dx, flow.retraction {:.3f} dx): drag and torque are off by more than that; "
               "leave flow.retraction out (it then follows tau) or set it to {:.2f} (docs/ibm.md, \"Retraction and tau\")",
               units.tau, radius_error_dx_, 100.0 * radius_error_dx_ / r_lat_, hydrodynamic_offset_dx(units.tau), retraction_,
               hydrodynamic_offset_dx(units.tau));
  shells_ = shells_at(r_lat_, retraction_);
  // One particle's markers; the markers of particle p are p's copy of them, global marker p * M + t.
  template_.clear();
  template_extent_y_ = 0;
  area_centroid_.setZero();
  for (const auto& shell : shells_)
    for (const auto& offset : shell.offsets) {
      template_.push_back({shell.area, offset});
      template_extent_y_ = std::max(template_extent_y_, std::abs(offset.y()));
      area_centroid_ += shell.area * offset;  // the sum hand_back_owed_momentum divides by sum A_M
    }
  particles_ = s.size();
  markers_.clear();
  stencils_.clear();
  // Split over ranks: which rank holds each lattice row (the markers' owners and peers follow from it).
  row_rank_.clear();
  if (domain_.split) {
    const auto& rows = lbm_->slab_rows();
    for (std::size_t r = 0; r < rows.size(); ++r) row_rank_.insert(row_rank_.end(), rows[r], static_cast<int>(r));
    if (static_cast<int>(row_rank_.size()) != grid.ny) throw Error("lbm_ibm: the slab rows do not cover the lattice");
  }
  held_.assign(s.size(), HeldForce{});
  owed_momentum_.assign(s.size(), Eigen::Vector3d::Zero());
  owed_angular_momentum_.assign(s.size(), Eigen::Vector3d::Zero());
  // inner fluid (of the lattice's density) moved as a solid body by the inner shells
  const double volume = 4.0 / 3.0 * std::numbers::pi * std::pow(phys_.particle_radius, 3);
  const double inner_fluid_mass = model_scene_.physics.fluid_density * volume;
  if (p_.str("inner_inertia") == "fluid" && !s.empty()) {
    inner_mass_ = std::min(inner_fluid_mass, s.mass[0]);
    inner_inertia_ = std::min(0.4 * inner_fluid_mass * phys_.particle_radius * phys_.particle_radius, s.inertia[0]);
    if (inner_fluid_mass > s.mass[0] * (1 + 1e-12) && log_)
      log_->info("lbm_ibm: inner fluid mass {:.4g} kg above the particle mass {:.4g} kg (lattice_speedup {}): alpha "
                 "capped at the particle mass (Stokes limit, docs/ibm.md)",
                 inner_fluid_mass, s.mass[0], speedup_);
  }
  // the warm-up's length in lattice steps: viscous times over the particle cloud's radius
  warmup_viscous_times_ = p_.real("warmup_viscous_times");
  {
    const double r_agg_lat = aggregate_radius_ / units.dx;
    warmup_steps_ = static_cast<long long>(std::ceil(warmup_viscous_times_ * r_agg_lat * r_agg_lat / units.nu_lat));
  }
  field_interval_ = p_.integer("field_interval");
  out_dir_ = scene.out_dir.empty() ? std::filesystem::path(".") : scene.out_dir;
  if (!model_scene_.integrator) throw Error("lbm_ibm: the run's integrator must be built before the flow");
  if (log_)
    log_->info("lbm_ibm: Rp = {:.3g} dx, {} marker shells ({} markers per particle, outer A_M = {:.3g} dx^2), "
               "lattice_speedup {}, lattice Re_p = {:.3g}, {} DEM steps per lattice step",
               r_lat_, shells_.size(), template_.size(), shells_[0].area, speedup_, re_p,
               units.substeps);
}

double LbmIbmFlow::retraction_at(double tau) const {
  return p_.has("retraction") ? p_.real("retraction") : hydrodynamic_offset_dx(tau);
}

std::vector<MarkerShell> LbmIbmFlow::shells_at(double r_lat, double retraction) const {
  return particle_shells(r_lat, p_.real("marker_spacing"), retraction, static_cast<int>(p_.integer("inner_layers")),
                         p_.str("marker_distribution"));
}

SlabCost LbmIbmFlow::slab_cost(const ParticleState& s, const UnitMap& units, const Grid& g, double cost) const {
  // What place_markers gives a rank whose slab is the rows [b, e): the markers with a stencil row
  // there, and every marker of the particles whose centre row is there. Per particle: prefix counts
  // of its markers by the first row of their stencil (rows first .. first + 2; by_first[f + 3] counts
  // first <= f), and apart the few whose stencil wraps around y.
  struct Particle {
    int owner_row;
    std::vector<int> by_first;  // prefix counts, size ny + 3
    std::vector<int> wrapping;  // first rows of the markers whose stencil wraps around y
    int markers;
  };
  const int ny = g.ny;
  const double r_lat = phys_.particle_radius / units.dx;
  const std::vector<MarkerShell> shells = shells_at(r_lat, retraction_at(units.tau));
  auto parts = std::make_shared<std::vector<Particle>>();
  for (std::size_t p = 0; p < s.size(); ++p) {
    const double yc = lattice_position(s.x[p], units.dx, g).y();
    Particle q{wrap(static_cast<int>(std::lround(yc)), ny), std::vector<int>(static_cast<std::size_t>(ny) + 3, 0), {}, 0};
    for (const auto& shell : shells)
      for (const auto& offset : shell.offsets) {
        const int first = roma_stencil(yc + offset.y()).first;
        ++q.markers;
        if (first < 0 || first + 2 >= ny) q.wrapping.push_back(first);
        else ++q.by_first[static_cast<std::size_t>(first) + 3];
      }
    for (std::size_t k = 1; k < q.by_first.size(); ++k) q.by_first[k] += q.by_first[k - 1];
    parts->push_back(std::move(q));
  }
  const double nodes_per_row = static_cast<double>(g.nx) * g.nz;
  return [parts, ny, cost, nodes_per_row](int b, int e) {
    long long markers = 0;
    for (const Particle& q : *parts) {
      // stencils that reach [b, e): first in [b - 2, e - 1], clipped to 0 .. ny - 3 (the others wrap)
      const int lo = std::max(b - 2, 0), hi = std::min(e - 1, ny - 3);
      int touching = hi >= lo ? q.by_first[static_cast<std::size_t>(hi) + 3] - q.by_first[static_cast<std::size_t>(lo) + 2] : 0;
      for (int first : q.wrapping)
        for (int k = 0; k < 3; ++k)
          if (const int y = wrap(first + k, ny); y >= b && y < e) {
            ++touching;
            break;
          }
      markers += q.owner_row >= b && q.owner_row < e ? q.markers : touching;
    }
    return nodes_per_row * (e - b) + cost * static_cast<double>(markers);
  };
}

void LbmIbmFlow::couple(const ParticleState& s) {
  double* field = lbm_->solver().force_field();
  place_markers(s);
  gather_node_moments();
  interpolate();
  clear_force_field(field);  // after interpolating: the moments' half-force correction reads it
  linear_reaction();
  forecast_motion(s);
  marker_forces();
  spread_forces(field);
  extra_forcing_passes(field);
  sample_marker_slip(field);
  reactions(s);
  hand_back_owed_momentum(s, field);
  have_held_ = true;
}

int LbmIbmFlow::rank_of_row(double y) const {
  if (row_rank_.empty()) return 0;
  return row_rank_[wrap(static_cast<int>(std::lround(y)), domain_.grid.ny)];
}

/// The markers this rank works on, in global marker order, with their stencils at the particles'
/// current positions: those with a stencil row in this rank's slab (it interpolates and spreads them)
/// and all markers of the particles it owns (it sums their reactions). Ownership is a function of the
/// replicated positions, so a particle that crosses a slab face moves to its new owner with no message.
/// Particles whose markers cannot reach the slab are skipped whole: O(N + markers near the slab).
void LbmIbmFlow::place_markers(const ParticleState& s) {
  const Grid& g = domain_.grid;
  const double dx = lbm_->units().dx;
  const bool split = domain_.split;
  const int me = lbm_->solver().comm().rank();
  const std::size_t np = s.size(), nt = template_.size();
  std::vector<Eigen::Vector3d> centre(np);
  for (std::size_t p = 0; p < np; ++p) centre[p] = lattice_position(s.x[p], dx, g);
  auto mine = [&](int y) { return row_rank_[wrap(y, g.ny)] == me; };
  owner_.assign(np, 0);
  std::vector<int> candidates;
  for (std::size_t p = 0; p < np; ++p) {
    owner_[p] = rank_of_row(centre[p].y());
    bool take = !split || owner_[p] == me;
    if (!take) {
      // every stencil row of p's markers lies within its markers' y-extent plus 1.5 rows
      const int lo = static_cast<int>(std::floor(centre[p].y() - template_extent_y_ - 1.5));
      const int hi = static_cast<int>(std::ceil(centre[p].y() + template_extent_y_ + 1.5));
      take = hi - lo + 1 >= g.ny;
      for (int y = lo; !take && y <= hi; ++y) take = mine(y);
    }
    if (take) candidates.push_back(static_cast<int>(p));
  }
  std::vector<MarkerStencil> st(candidates.size() * nt);
  std::vector<char> keep(st.size());
  const long long n = static_cast<long long>(st.size());
#pragma omp parallel for schedule(static) num_threads(threads())
  for (long long k = 0; k < n; ++k) {
    const int p = candidates[static_cast<std::size_t>(k) / nt];
    st[k] = stencil_at(centre[p] + template_[static_cast<std::size_t>(k) % nt].offset);
    keep[k] = !split || owner_[p] == me || mine(st[k].y.first) || mine(st[k].y.first + 1) || mine(st[k].y.first + 2);
  }
  markers_.clear();
  stencils_.clear();
  first_marker_.assign(np + 1, 0);
  for (std::size_t c = 0, k = 0; c < candidates.size(); ++c) {
    const int p = candidates[c];
    for (std::size_t t = 0; t < nt; ++t, ++k) {
      if (!keep[k]) continue;
      Marker m;
      m.particle = p;
      m.area = template_[t].area;
      m.offset = template_[t].offset;
      markers_.push_back(m);
      stencils_.push_back(st[k]);
    }
    first_marker_[p + 1] = static_cast<int>(markers_.size());
  }
  for (std::size_t p = 1; p <= np; ++p) first_marker_[p] = std::max(first_marker_[p], first_marker_[p - 1]);
  weight_sums_.resize(markers_.size());
  for (std::size_t k = 0; k < markers_.size(); ++k)
    weight_sums_[k] = weight_sum(stencils_[k], domain_);  // every interpolation of this step divides by it
  local_markers_sum_ += static_cast<double>(markers_.size());
  ++placements_;
  if (!split) return;
  // The ranks each marker's row sums go to: the ranks holding its stencil rows send their partial
  // sums to each other and to the particle's owner. Both sides list the markers in global order.
  peers_.clear();
  std::vector<int> peer_of(static_cast<std::size_t>(lbm_->solver().comm().size()), -1);
  auto peer = [&](int q) -> Peer& {
    if (peer_of[q] < 0) {
      peer_of[q] = static_cast<int>(peers_.size());
      peers_.push_back(Peer{q, {}, {}, {}, {}});
    }
    return peers_[peer_of[q]];
  };
  for (std::size_t k = 0; k < markers_.size(); ++k) {
    int held[4];
    int nh = 0;
    for (int b = 0; b < 3; ++b) {
      const int q = row_rank_[wrap(stencils_[k].y.first + b, g.ny)];
      if (std::find(held, held + nh, q) == held + nh) held[nh++] = q;
    }
    const bool holds = std::find(held, held + nh, me) != held + nh;
    for (int i = 0; i < nh; ++i)
      if (held[i] != me) peer(held[i]).receive.push_back(static_cast<int>(k));
    if (!holds) continue;
    const int owner = owner_[markers_[k].particle];
    if (std::find(held, held + nh, owner) == held + nh) held[nh++] = owner;
    for (int i = 0; i < nh; ++i)
      if (held[i] != me) peer(held[i]).send.push_back(static_cast<int>(k));
  }
}

/// The moments of every node under a stencil, once per node.
void LbmIbmFlow::gather_node_moments() { node_moments_.gather(lbm_->solver(), domain_, stencils_, threads()); }

/// rho_M and j_M at every marker, from the populations of the current lattice.
void LbmIbmFlow::interpolate() {
  const auto uf = lbm_->solver().uniform_force();
  // the uniform body force's half step acts on the velocity of this collision
  const Eigen::Vector3d half_uniform_force(0.5 * uf[0], 0.5 * uf[1], 0.5 * uf[2]);
  const long long n = static_cast<long long>(markers_.size());
  rows_.assign(12 * markers_.size(), 0.0);
#pragma omp parallel for schedule(static) num_threads(threads())
  for (long long k = 0; k < n; ++k) {
    const RowSums<4> r = node_moments_.interpolate_rows(stencils_[k], domain_);
    std::copy(&r.v[0][0], &r.v[0][0] + 12, rows_.data() + 12 * k);
  }
  exchange_rows(rows_, 4);
#pragma omp parallel for schedule(static) num_threads(threads())
  for (long long k = 0; k < n; ++k) {
    Marker& m = markers_[k];
    RowSums<4> r;
    std::copy(rows_.data() + 12 * k, rows_.data() + 12 * (k + 1), &r.v[0][0]);
    const Moments q = moments_from_rows(r, weight_sums_[k]);
    m.rho = q.rho;
    m.j = q.j + half_uniform_force;
  }
}

void LbmIbmFlow::exchange_rows(std::vector<double>& rows, int k) {
  if (!domain_.split) return;
  const Communicator& comm = lbm_->solver().comm();
  const std::size_t w = 3 * static_cast<std::size_t>(k);
  std::vector<Communicator::Message> sends, receives;
  const int tag = 200 + k;
  for (Peer& pr : peers_) {
    pr.send_buffer.resize(pr.send.size() * w);
    for (std::size_t i = 0; i < pr.send.size(); ++i)
      std::copy_n(rows.data() + w * pr.send[i], w, pr.send_buffer.data() + w * i);
    pr.receive_buffer.resize(pr.receive.size() * w);
    if (!pr.send.empty())
      sends.push_back({pr.rank, tag, pr.send_buffer.data(), pr.send_buffer.size() * sizeof(double)});
    if (!pr.receive.empty())
      receives.push_back({pr.rank, tag, pr.receive_buffer.data(), pr.receive_buffer.size() * sizeof(double)});
    sent_values_sum_ += static_cast<double>(pr.send_buffer.size());
  }
  ++exchanges_;
  const double wait0 = comm.exchange_seconds(), cpu0 = cpu_now();
  comm.start_exchange(sends, receives);
  comm.finish_exchange();
  t_ibm_wait_ += comm.exchange_seconds() - wait0;
  t_ibm_comm_cpu_ += cpu_now() - cpu0;
  // Each row has one holder: its sum is copied, not added, so every rank has one rank's value exactly.
  const int ny = domain_.grid.ny;
  for (const Peer& pr : peers_)
    for (std::size_t i = 0; i < pr.receive.size(); ++i) {
      const int m = pr.receive[i];
      for (int b = 0; b < 3; ++b)
        if (row_rank_[wrap(stencils_[m].y.first + b, ny)] == pr.rank)
          std::copy_n(pr.receive_buffer.data() + w * i + k * b, k, rows.data() + w * m + k * b);
    }
}

void LbmIbmFlow::sum_particle_arrays(std::vector<double>& v) {
  if (!domain_.split) return;
  const double cpu0 = cpu_now();
  lbm_->solver().comm().sum(v.data(), v.size());
  t_ibm_comm_cpu_ += cpu_now() - cpu0;
}

void LbmIbmFlow::particle_reactions(std::vector<Eigen::Vector3d>& force, std::vector<Eigen::Vector3d>* torque) {
  const std::size_t np = held_.size();
  const int me = lbm_->solver().comm().rank();
  force.assign(np, Eigen::Vector3d::Zero());
  if (torque) torque->assign(np, Eigen::Vector3d::Zero());
  // the owner sums over all of its particle's markers, in global marker order
  for (const auto& m : markers_) {
    if (owner_[m.particle] != me) continue;
    force[m.particle] -= m.force;
    if (torque) (*torque)[m.particle] -= m.offset.cross(m.force);
  }
  if (!domain_.split) return;
  std::vector<double> v(6 * np);
  for (std::size_t p = 0; p < np; ++p)
    for (int a = 0; a < 3; ++a) v[6 * p + a] = force[p][a], v[6 * p + 3 + a] = torque ? (*torque)[p][a] : 0.0;
  sum_particle_arrays(v);
  for (std::size_t p = 0; p < np; ++p)
    for (int a = 0; a < 3; ++a) {
      force[p][a] = v[6 * p + a];
      if (torque) (*torque)[p][a] = v[6 * p + 3 + a];
    }
}

/// The force field at every marker (over every rank's rows).
std::vector<Eigen::Vector3d> LbmIbmFlow::field_at_markers(const double* field) {
  const long long n = static_cast<long long>(markers_.size());
  rows_.assign(9 * markers_.size(), 0.0);
#pragma omp parallel for schedule(static) num_threads(threads())
  for (long long k = 0; k < n; ++k) {
    const RowSums<3> r = interpolate_field_rows(stencils_[k], domain_, field);
    std::copy(&r.v[0][0], &r.v[0][0] + 9, rows_.data() + 9 * k);
  }
  exchange_rows(rows_, 3);
  std::vector<Eigen::Vector3d> f(markers_.size());
#pragma omp parallel for schedule(static) num_threads(threads())
  for (long long k = 0; k < n; ++k) {
    RowSums<3> r;
    std::copy(rows_.data() + 9 * k, rows_.data() + 9 * (k + 1), &r.v[0][0]);
    const double wsum = weight_sums_[k];
    const Eigen::Vector3d t(r.total(0), r.total(1), r.total(2));
    f[k] = wsum > 0 ? Eigen::Vector3d(t / wsum) : t;
  }
  return f;
}

/// Zero the IBM's force field, rebuilt every lattice step: only spreading writes it, under the
/// stencils, so after one full clear only last step's stencil cells can be non-zero.
void LbmIbmFlow::clear_force_field(double* field) {
  const std::size_t n = domain_.cells();
  if (!field_cleared_) {
    std::fill(field, field + 3 * n, 0.0);
    field_cleared_ = true;
  } else {
    for (const std::size_t c : node_moments_.previous_cells()) field[c] = field[n + c] = field[2 * n + c] = 0.0;
  }
}

/// The reaction -sum F_M is linear in the particle's velocity (u_M = v + omega x r_M):
///   F(v, omega) = beta v + F_rest,  T(v, omega) = beta_rot omega + T_rest   (isotropic parts; docs/ibm.md).
void LbmIbmFlow::linear_reaction() {
  const UnitMap& units = lbm_->units();
  const double beta_to_si = units.rho * units.dx * units.dx * units.dx / units.dt;  // lattice beta -> kg/s
  coupling_.assign(held_.size(), ParticleCoupling{});
  const int me = lbm_->solver().comm().rank();
  for (const auto& m : markers_) {  // the owner sums over all of its particle's markers, in global order
    if (owner_[m.particle] != me) continue;
    ParticleCoupling& pc = coupling_[m.particle];
    pc.force_at_rest += 2.0 * m.area * m.j;
    pc.torque_at_rest += m.offset.cross(2.0 * m.area * m.j);
    pc.beta_lat -= 2.0 * m.area * m.rho;
    pc.beta_rot_lat -= 2.0 * m.area * m.rho * (2.0 / 3.0) * m.offset.squaredNorm();
    pc.area += m.area;
    pc.area_r2 += m.area * m.offset.squaredNorm();
  }
  if (domain_.split) {  // zeros on the other ranks: the sum is the owner's value on every rank
    constexpr std::size_t w = 10;
    std::vector<double> v(w * coupling_.size());
    for (std::size_t p = 0; p < coupling_.size(); ++p) {
      const ParticleCoupling& pc = coupling_[p];
      double* q = v.data() + w * p;
      for (int a = 0; a < 3; ++a) q[a] = pc.force_at_rest[a], q[3 + a] = pc.torque_at_rest[a];
      q[6] = pc.beta_lat, q[7] = pc.beta_rot_lat, q[8] = pc.area, q[9] = pc.area_r2;
    }
    sum_particle_arrays(v);
    for (std::size_t p = 0; p < coupling_.size(); ++p) {
      ParticleCoupling& pc = coupling_[p];
      const double* q = v.data() + w * p;
      for (int a = 0; a < 3; ++a) pc.force_at_rest[a] = q[a], pc.torque_at_rest[a] = q[3 + a];
      pc.beta_lat = q[6], pc.beta_rot_lat = q[7], pc.area = q[8], pc.area_r2 = q[9];
    }
  }
  for (auto& pc : coupling_) {
    pc.beta = pc.beta_lat * beta_to_si;
    pc.beta_rot = pc.beta_rot_lat * beta_to_si * units.dx * units.dx;
  }
}

/// Each particle's mean velocity over the coming DEM sub-steps, forecast by the integrator from the
/// linear form: the fluid is forced towards the motion the particle will have (no lag between the
/// two, stable for any density ratio; docs/ibm.md, "Linear force form, prediction").
void LbmIbmFlow::forecast_motion(const ParticleState& s) {
  const UnitMap& units = lbm_->units();
  const double force_to_si = units.force_to_si(1.0);
  const long long substeps = std::max<long long>(1, units.substeps);
  const double dt_dem = units.dt / static_cast<double>(substeps);
  // The integrator's forecast, when it declares one (modules/capabilities/velocity_forecast.hpp).
  const auto* forecast = dynamic_cast<const modules::VelocityForecast*>(model_scene_.integrator);
  auto mean_velocity = [&](double m_eff, const Eigen::Vector3d& v0, const Eigen::Vector3d& gamma, double beta, double dt,
                           long long steps) {
    return forecast ? forecast->mean_velocity(m_eff, v0, gamma, beta, dt, steps) : modules::inertia_free_forecast(v0, gamma, beta);
  };
  for (std::size_t p = 0; p < coupling_.size(); ++p) {
    ParticleCoupling& pc = coupling_[p];
    if (fixed_) {
      pc.v.setZero();
      pc.omega.setZero();
    } else {
      // Only the inertia and the hydrodynamic linear form enter: the pair forces are stiff and change
      // within nanoseconds (Born wall), so holding them over a lattice step would force the fluid with
      // a velocity the particle has only briefly (and drive bonded pairs apart). What the particle
      // does differently is handed to the fluid at the next lattice step (momentum_correction).
      pc.v = mean_velocity(s.mass[p] - inner_mass_, s.v[p], pc.force_at_rest * force_to_si, pc.beta, dt_dem, substeps);
      pc.omega = mean_velocity(s.inertia[p] - inner_inertia_, s.omega[p], pc.torque_at_rest * force_to_si * units.dx,
                               pc.beta_rot, dt_dem, substeps);
    }
    pc.v_lat = pc.v * (units.dt / units.dx);
    pc.omega_lat = pc.omega * units.dt;
  }
}

/// F_M = 2 A_M (rho_M u_M - j_M): the momentum exchange of a full-way bounce-back,
/// sum_i [f(-c_i) - f(c_i) + 2 w_i rho (c_i.u)/c_s^2] c_i (docs/ibm.md, "Marker force").
void LbmIbmFlow::marker_forces() {
  const long long n = static_cast<long long>(markers_.size());
#pragma omp parallel for schedule(static) num_threads(threads())
  for (long long k = 0; k < n; ++k) {
    Marker& m = markers_[k];
    const ParticleCoupling& pc = coupling_[m.particle];
    m.velocity = pc.v_lat + pc.omega_lat.cross(m.offset);
    m.force = 2.0 * m.area * (m.rho * m.velocity - m.j);
  }
}

/// F_M into the force field (serial: the stencils of neighbouring markers overlap), into this rank's
/// rows, in global marker order: every node sums its markers in one rank's order.
void LbmIbmFlow::spread_forces(double* field) const {
  for (std::size_t k = 0; k < markers_.size(); ++k) spread(stencils_[k], domain_, markers_[k].force, field);
}

/// Further direct-forcing passes (forcing_iterations > 1): correct the slip left at the markers.
void LbmIbmFlow::extra_forcing_passes(double* field) {
  const long long n = static_cast<long long>(markers_.size());
  for (int pass = 1; pass < iterations_; ++pass) {
    std::vector<Eigen::Vector3d> correction(markers_.size());
    const std::vector<Eigen::Vector3d> f = field_at_markers(field);
#pragma omp parallel for schedule(static) num_threads(threads())
    for (long long k = 0; k < n; ++k) {
      const Marker& m = markers_[k];
      const Eigen::Vector3d u_fluid = (m.j + 0.5 * f[k]) / m.rho;
      correction[k] = 2.0 * m.area * m.rho * (m.velocity - u_fluid);
    }
    for (std::size_t k = 0; k < markers_.size(); ++k) {
      markers_[k].force += correction[k];
      spread(stencils_[k], domain_, correction[k], field);
    }
  }
}

/// The largest slip |u_fluid - u_M| left after the last pass (summary), every 50 lattice steps.
void LbmIbmFlow::sample_marker_slip(const double* field) {
  if (particles_ * template_.size() == 0 || lattice_steps_ % 50 != 0) return;  // the same on every rank
  max_marker_slip_ = 0;
  const std::vector<Eigen::Vector3d> f = field_at_markers(field);
  for (std::size_t k = 0; k < markers_.size(); ++k) {
    const Marker& m = markers_[k];
    const Eigen::Vector3d u_fluid = (m.j + 0.5 * f[k]) / m.rho;
    max_marker_slip_ = std::max(max_marker_slip_, (u_fluid - m.velocity).norm());
  }
  if (domain_.split) {
    const double cpu0 = cpu_now();
    lbm_->solver().comm().max(&max_marker_slip_, 1);
    t_ibm_comm_cpu_ += cpu_now() - cpu0;
  }
}

/// The reactions -sum F_M, -sum r_M x F_M on each particle and the linear form held over the DEM
/// sub-steps (add_forces).
void LbmIbmFlow::reactions(const ParticleState& s) {
  const UnitMap& units = lbm_->units();
  const double force_to_si = units.force_to_si(1.0);
  const std::size_t np = held_.size();
  std::vector<Eigen::Vector3d> force, torque;
  particle_reactions(force, &torque);
  for (std::size_t p = 0; p < np; ++p) {
    const ParticleCoupling& pc = coupling_[p];
    HeldForce& h = held_[p];
    h.v_ref = pc.v;
    h.omega_ref = pc.omega;
    h.force = force[p] * force_to_si;
    h.torque = torque[p] * force_to_si * units.dx;
    if (fixed_) {
      // pinned: a stiff drag towards rest, no other force (the measured reaction is kept in h.force)
      h.alpha = h.alpha_rot = 0;
      h.beta = -1e12 * std::max(s.mass[p], 1e-30) / std::max(model_scene_.dt, 1e-30);
      h.beta_rot = -1e12 * std::max(s.inertia[p], 1e-30) / std::max(model_scene_.dt, 1e-30);
      h.gamma.setZero();
      h.gamma_rot.setZero();
      continue;
    }
    h.beta = pc.beta;
    h.beta_rot = pc.beta_rot;
    h.gamma = h.force - h.beta * h.v_ref;
    h.gamma_rot = h.torque - h.beta_rot * h.omega_ref;
    h.alpha = inner_mass_;
    h.alpha_rot = inner_inertia_;
  }
}

/// Hand the momentum the particles received through beta since the last lattice step (end_step) to
/// the fluid: a uniform force over each particle's markers for the momentum, a rigid rotation about
/// their area centroid for the angular momentum (no net force: the linear balance stays exact).
void LbmIbmFlow::hand_back_owed_momentum(const ParticleState& s, double* field) {
  if (fixed_) return;
  const std::size_t np = held_.size();
  if (correction_ == "total" && np > 1) {
    // The sum over the particles (internal pair forces cancel), shared equally; the angular part
    // about the origin: sum (L_p + x_p x E_p) = N (x_c x E/N) + N L'  =>  L' = (L_tot - x_c x E_tot) / N.
    Eigen::Vector3d total_p = Eigen::Vector3d::Zero(), total_l = Eigen::Vector3d::Zero(),
                    centroid = Eigen::Vector3d::Zero();
    for (std::size_t p = 0; p < np; ++p) {
      total_p += owed_momentum_[p];
      total_l += owed_angular_momentum_[p] + s.x[p].cross(owed_momentum_[p]);
      centroid += s.x[p];
    }
    centroid /= static_cast<double>(np);
    const Eigen::Vector3d share_p = total_p / static_cast<double>(np),
                          share_l = (total_l - centroid.cross(total_p)) / static_cast<double>(np);
    for (std::size_t p = 0; p < np; ++p) {
      owed_momentum_[p] = share_p;
      owed_angular_momentum_[p] = share_l + (centroid - s.x[p]).cross(share_p);  // x_p x share_p + this sums to total_l
    }
  }
  const UnitMap& units = lbm_->units();
  for (std::size_t p = 0; p < np; ++p) {
    // a fraction of what is owed, the rest stays owed: a first-order low-pass of the hand-back
    const Eigen::Vector3d momentum = hand_back_fraction_ * owed_momentum_[p] * (units.dt / (units.rho * std::pow(units.dx, 4)));
    const Eigen::Vector3d angular =
        hand_back_fraction_ * owed_angular_momentum_[p] * (units.dt / (units.rho * std::pow(units.dx, 5)));
    owed_momentum_[p] *= 1.0 - hand_back_fraction_;
    owed_angular_momentum_[p] *= 1.0 - hand_back_fraction_;
    if (momentum.squaredNorm() == 0.0 && angular.squaredNorm() == 0.0) continue;
    const ParticleCoupling& pc = coupling_[p];
    const Eigen::Vector3d area_centroid = area_centroid_ / pc.area;
    for (int k = first_marker_[p]; k < first_marker_[p + 1]; ++k) {  // this rank's markers of p
      const Marker& m = markers_[k];
      const Eigen::Vector3d f =
          -momentum * (m.area / pc.area) - (1.5 * m.area / pc.area_r2) * angular.cross(m.offset - area_centroid);
      spread(stencils_[k], domain_, f, field);
    }
  }
}

/// The warm-up (docs/ibm.md, "Start-up"). Started as an undisturbed shear through resting particles,
/// the fluid meets the aggregate impulsively: until the disturbance has diffused over the aggregate
/// (R_agg^2/nu) the particles feel up to |beta|/(6 pi mu a) (16 at Rp = 2 dx, tau = 1) times the
/// Stokes force, enough to break bonds as strong as the flow's force scale (F*n = 1). Here the
/// particles stay where they are and every marker is forced with the rigid-body motion of the
/// undisturbed shear about the centroid, u(x_c) + Omega x (x - x_c), Omega = gamma-dot/2 e_y (the
/// motion of a torque-free, force-free rigid cluster to leading order); in Stokes flow the flow
/// field depends on the instantaneous positions and velocities only, so this is the flow the run
/// would have had at t = 0 without the fluid's inertia. The lattice's step count then starts at zero.
void LbmIbmFlow::warm_up(const ParticleState& s) {
  double* field = lbm_->solver().force_field();
  const UnitMap& units = lbm_->units();
  const Eigen::Vector3d centre = s.centroid();
  const Eigen::Vector3d spin(0.0, fixed_ ? 0.0 : 0.5 * phys_.shear_rate, 0.0);
  const Eigen::Vector3d drift = fixed_ ? Eigen::Vector3d::Zero() : undisturbed_velocity(centre);
  place_markers(s);
  const long long sample_at = warmup_steps_ - std::max<long long>(1, warmup_steps_ / 10);
  Eigen::VectorXd sampled = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(s.size()));
  for (long long k = 0; k < warmup_steps_; ++k) {
    gather_node_moments();
    interpolate();
    clear_force_field(field);
    linear_reaction();
    for (std::size_t p = 0; p < coupling_.size(); ++p) {
      ParticleCoupling& pc = coupling_[p];
      pc.v = drift + spin.cross(s.x[p] - centre);
      pc.omega = spin;
      pc.v_lat = pc.v * (units.dt / units.dx);
      pc.omega_lat = pc.omega * units.dt;
    }
    marker_forces();
    spread_forces(field);
    extra_forcing_passes(field);
    if (k == sample_at || k + 1 == warmup_steps_) {
      std::vector<Eigen::Vector3d> reaction;
      particle_reactions(reaction, nullptr);
      Eigen::VectorXd f = Eigen::VectorXd::Zero(sampled.size());
      for (std::size_t p = 0; p < reaction.size(); ++p) f.segment<3>(3 * static_cast<Eigen::Index>(p)) = reaction[p];
      if (k + 1 == warmup_steps_) warmup_force_change_ = (f - sampled).norm() / std::max(f.norm(), 1e-300);
      sampled = f;
    }
    lbm_->warmup_step();
  }
  lbm_->restart_time();
  // the resolved forces of the rigid motion over free draining's zeta (v - u(x)), summed magnitudes:
  // the shielding of the whole aggregate (rpy's validation `shielding` computes the same ratio)
  double resolved = 0.0, free_draining = 0.0;
  const double zeta = 6.0 * std::numbers::pi * phys_.fluid_viscosity * phys_.particle_radius;
  for (std::size_t p = 0; p < s.size(); ++p) {
    resolved += sampled.segment<3>(3 * static_cast<Eigen::Index>(p)).norm() * units.force_to_si(1.0);
    free_draining += zeta * (drift + spin.cross(s.x[p] - centre) - undisturbed_velocity(s.x[p])).norm();
  }
  warmup_shielding_ = free_draining > 0.0 ? resolved / free_draining : 0.0;
  if (log_)
    log_->info("lbm_ibm: warm-up of {} lattice steps ({} viscous times R_agg^2/nu, R_agg = {:.4g} m) with the "
               "particles in rigid-body motion; the reactions changed by {:.3g} (relative) over its last tenth and are "
               "{:.4g} of free draining's (summed magnitudes)",
               warmup_steps_, warmup_viscous_times_, aggregate_radius_, warmup_force_change_, warmup_shielding_);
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
    if (lattice_steps_ == 0 && warmup_steps_ > 0) warm_up(s);
    const double cpu0 = cpu_now(), comm0 = t_ibm_comm_cpu_;
    couple(s);
    t_ibm_cpu_ += cpu_now() - cpu0 - (t_ibm_comm_cpu_ - comm0);
    ++lattice_steps_;
  }
  const auto t_mid = Clk::now();
  lbm_->begin_step(s, c);
  const auto t_after = Clk::now();
  if (lattice_step) {
    t_ibm_ += secs(t_in, t_mid);
    t_lattice_ += secs(t_mid, t_after);
    if (pert_index_wanted() && lbm_->solver().steps() % field_interval_ == 0)
      write_perturbation(lbm_->solver().steps(), lbm_->lattice_time());
  }
  last_x_ = s.x;
  last_v_ = s.v;
  last_omega_ = s.omega;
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
    owed_momentum_[p] += held_[p].beta * (s.v[p] - held_[p].v_ref) * c.dt;
    owed_angular_momentum_[p] += held_[p].beta_rot * (s.omega[p] - held_[p].omega_ref) * c.dt;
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
  a.put("owed_momentum", owed_momentum_);
  a.put("owed_angular_momentum", owed_angular_momentum_);
  a.put("diagnostics", std::vector<double>{have_held_ ? 1.0 : 0.0, static_cast<double>(lattice_steps_), max_marker_slip_});
  a.put("warmup", std::vector<double>{warmup_force_change_, warmup_shielding_});  // the summary's, after a resume
  // wall clock: kept for the summary's cost split, not part of the physics
  a.put("timing", std::vector<double>{t_lattice_, t_ibm_, t_dem_, static_cast<double>(dem_intervals_)});
  // no marker state: the markers, their stencils and forces are rebuilt at every lattice step before use
  a.put("last_x", last_x_);
  a.put("last_v", last_v_);
  a.put("last_omega", last_omega_);
  if (pert_) pert_->index().save(a.scope("perturbation"));
}

void LbmIbmFlow::restore(const StateArchive::Scope& a) {
  const std::size_t np = held_.size();
  const auto& held = a.doubles("held", kHeldDoubles * np);
  auto owed_momentum = a.vectors("owed_momentum", np), owed_angular = a.vectors("owed_angular_momentum", np);
  const auto& diagnostics = a.doubles("diagnostics", 3);
  const auto& timing = a.doubles("timing", 4);
  lbm_->restore(a.scope("lbm"));
  for (std::size_t p = 0; p < np; ++p) {
    const double* v = held.data() + kHeldDoubles * p;
    HeldForce& h = held_[p];
    h.alpha = v[0], h.beta = v[1], h.alpha_rot = v[2], h.beta_rot = v[3];
    std::size_t k = 4;
    for (auto* w : {&h.gamma, &h.gamma_rot, &h.force, &h.torque, &h.v_ref, &h.omega_ref})
      for (int c = 0; c < 3; ++c) (*w)[c] = v[k++];
  }
  owed_momentum_ = std::move(owed_momentum);
  owed_angular_momentum_ = std::move(owed_angular);
  have_held_ = diagnostics[0] != 0.0;
  lattice_steps_ = static_cast<long long>(diagnostics[1]);
  max_marker_slip_ = diagnostics[2];
  if (a.has("warmup")) {  // absent in checkpoints written before the warm-up existed
    const auto& w = a.doubles("warmup", 2);
    warmup_force_change_ = w[0], warmup_shielding_ = w[1];
  }
  t_lattice_ = timing[0], t_ibm_ = timing[1], t_dem_ = timing[2];
  dem_intervals_ = static_cast<long long>(timing[3]);
  last_x_ = a.vectors("last_x");
  last_v_ = a.vectors("last_v");
  last_omega_ = a.vectors("last_omega");
  // The force field is restored with the lattice; clear it in full at the next lattice step (the
  // stencil cells of the last step are not saved).
  field_cleared_ = false;
  if (pert_index_wanted() && lbm_->solver().comm().root()) saved_perturbation_ = FrameIndex::load(a.scope("perturbation"));
}

std::vector<std::string> LbmIbmFlow::files() const {
  auto f = lbm_->files();
  if (pert_index_wanted() && lbm_->solver().comm().root()) {
    const std::string name = p_.str("field_file") + "-perturbation";
    f.push_back(name + ".h5");
    f.push_back(name + ".xdmf");
  }
  return f;
}

void LbmIbmFlow::open_files(bool resume) {
  lbm_->open_files(resume);
  if (!pert_index_wanted()) return;
  if (lbm_->solver().comm().root())  // written once, by rank 0
    pert_ = std::make_unique<PerturbationWriter>(out_dir_, p_.str("field_file") + "-perturbation", lbm_->output_region(),
                                               lbm_->solver().grid(), lbm_->units(),
                                               phys_.shear_rate, 2.0 * phys_.shear_rate * phys_.particle_radius,
                                               resume ? &saved_perturbation_ : nullptr);
  if (!resume) write_perturbation(0, 0.0);
}

void LbmIbmFlow::write_perturbation(long long step, double time_s) {
  if (pert_)
    pert_->write(lbm_->solver(), step, time_s);
  else if (lbm_->solver().split())
    lbm_->solver().send_fields(lbm_->output_region());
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
  for (const auto& o : owed_momentum_) e += o;
  return e;
}

Eigen::Vector3d LbmIbmFlow::fluid_momentum() const {
  const LatticeSolver& sol = lbm_->solver();
  Eigen::Vector3d j = Eigen::Vector3d::Zero();
  sol.for_each_node([&](int, int, int, std::size_t cell) {
    for (int i = 0; i < kQ; ++i) {
      const double f = sol.population(i, cell);
      j += f * Eigen::Vector3d(kCx[i], kCy[i], kCz[i]);
    }
  });
  sol.comm().sum(j.data(), 3);
  const UnitMap& units = lbm_->units();
  return j * (units.rho * std::pow(units.dx, 4) / units.dt);
}

Eigen::Vector3d LbmIbmFlow::mean_fluid_velocity() const {
  const LatticeSolver& sol = lbm_->solver();
  const std::size_t n = sol.grid().cells();
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  sol.for_each_node([&](int, int, int, std::size_t cell) {
    double rho;
    std::array<double, 3> v;
    sol.node(cell, rho, v);
    m += Eigen::Vector3d(v[0], v[1], v[2]);
  });
  sol.comm().sum(m.data(), 3);
  const UnitMap& units = lbm_->units();
  return m / static_cast<double>(n) * (units.dx / units.dt);
}

void LbmIbmFlow::summary(nlohmann::json& j) const {
  lbm_->summary(j);
  nlohmann::json b;
  const UnitMap& units = lbm_->units();
  const double nu_phys = phys_.fluid_viscosity / phys_.fluid_density;
  b["kernel"] = "roma_3point";
  b["coupling"] = "niu2006_momentum_exchange";
  b["radius_dx"] = r_lat_;
  b["shells"] = nlohmann::json::array();
  for (const auto& s : shells_)
    b["shells"].push_back({{"radius_dx", s.radius}, {"markers", s.offsets.size()}, {"area_dx2", s.area}});
  b["markers_total"] = particles_ * template_.size();
  b["slab_marker_cost"] = p_.real("slab_marker_cost");
  // On one rank: the IBM's wall time per marker over the lattice's per node, the slab_marker_cost that
  // would balance this run (both with the run's threads).
  if (!domain_.split && t_lattice_ > 0 && particles_ * template_.size() > 0)
    b["marker_cost_nodes_measured"] = (t_ibm_ / static_cast<double>(particles_ * template_.size())) /
                                      (t_lattice_ / static_cast<double>(lbm_->solver().grid().cells()));
  b["forcing_iterations"] = iterations_;
  b["retraction_dx"] = retraction_;
  b["retraction_source"] = p_.has("retraction") ? "flow.retraction" : "measured offset at this tau";
  b["expected_radius_error_dx"] = radius_error_dx_;  // expected R_h - Rp at this tau (docs/ibm.md)
  b["lattice_speedup"] = speedup_;
  b["fixed"] = fixed_;
  b["inner_mass_kg"] = inner_mass_;
  b["inner_inertia_kg_m2"] = inner_inertia_;
  b["max_marker_slip_lattice"] = max_marker_slip_;
  b["warmup"] = {{"viscous_times", warmup_viscous_times_},
                 {"lattice_steps", warmup_steps_},
                 {"force_change_last_tenth", warmup_force_change_},
                 {"shielding_ratio", warmup_shielding_}};
  // dimensionless numbers of the run
  b["dimensionless"] = {
      {"particle_reynolds_physical", phys_.shear_rate * phys_.particle_radius * phys_.particle_radius / nu_phys},
      {"particle_reynolds_lattice", units.particle_reynolds},
      {"mach", units.mach},
      {"tau", units.tau},
      {"substeps_per_lattice_step", units.substeps},
      {"shear_rate_lattice", units.shear_rate_lat},
      {"radius_dx", r_lat_},
      {"aggregate_radius_m", aggregate_radius_},
      {"aggregate_reynolds_lattice", speedup_ * phys_.shear_rate * aggregate_radius_ * aggregate_radius_ / nu_phys},
  };
  b["timing_s"] = {{"lattice", t_lattice_}, {"ibm", t_ibm_}, {"ibm_cpu", t_ibm_cpu_}, {"dem", t_dem_},
                   {"lattice_steps", lattice_steps_},
                   {"dem_steps", dem_intervals_ + (have_exit_ ? 1 : 0)}};
  if (lattice_steps_ > 0)
    b["cost_per_lattice_step_s"] = {{"lattice", t_lattice_ / lattice_steps_},
                                    {"ibm", t_ibm_ / lattice_steps_},
                                    {"ibm_cpu", t_ibm_cpu_ / lattice_steps_},
                                    {"dem", t_dem_ / lattice_steps_}};
  if (domain_.split) {
    // per rank: the IBM's time (its wait for the other ranks' row sums included) and its markers
    nlohmann::json m = rank_costs_.is_object() ? rank_costs_ : nlohmann::json::object();
    m["markers_rank0"] = markers_.size();
    m["ibm_wait_s_rank0"] = t_ibm_wait_;
    m["peers_rank0"] = peers_.size();
    if (m.contains("ibm_s") && lattice_steps_ > 0) {
      double worst = 0;
      for (const auto& t : m["ibm_s"]) worst = std::max(worst, t.get<double>());
      m["ibm_s_per_lattice_step_max"] = worst / static_cast<double>(lattice_steps_);
      double worst_cpu = 0;
      for (const auto& t : m["ibm_cpu_s"]) worst_cpu = std::max(worst_cpu, t.get<double>());
      m["ibm_cpu_s_per_lattice_step_max"] = worst_cpu / static_cast<double>(lattice_steps_);
    }
    b["mpi"] = m;
    // the communicator's wait counts the IBM's exchanges too; the lattice's halo wait is the rest
    if (j.contains("lbm") && j["lbm"].contains("mpi") && j["lbm"]["mpi"].contains("halo_wait_s_rank0"))
      j["lbm"]["mpi"]["halo_wait_s_rank0"] = j["lbm"]["mpi"]["halo_wait_s_rank0"].get<double>() - t_ibm_wait_;
  }
  nlohmann::json pf = nlohmann::json::array();
  for (const auto& h : held_)
    pf.push_back({{"force_N", {h.force.x(), h.force.y(), h.force.z()}},
                  {"torque_N_m", {h.torque.x(), h.torque.y(), h.torque.z()}}});
  if (held_.size() <= 8) b["particles"] = pf;
  b["perturbation_frames"] = pert_ ? pert_->frames() : 0;
  j["ibm"] = b;
  if (validation_ != "none") j["validation"] = validation_result();
}

void LbmIbmFlow::finish() {
  lbm_->finish();
  if (!domain_.split) return;
  // every rank's IBM cost, to rank 0's summary
  const std::vector<double> mine{t_ibm_, t_ibm_wait_, local_markers_sum_ / std::max(1.0, placements_),
                                 sent_values_sum_ / std::max(1.0, exchanges_), t_ibm_cpu_};
  std::vector<std::uint8_t> bytes(mine.size() * sizeof(double));
  std::memcpy(bytes.data(), mine.data(), bytes.size());
  std::vector<std::vector<std::uint8_t>> all;
  lbm_->solver().comm().gather(bytes, all);
  rank_costs_ = nlohmann::json::object();
  for (const auto& r : all) {
    double v[5] = {};
    std::memcpy(v, r.data(), std::min(r.size(), sizeof v));
    rank_costs_["ibm_s"].push_back(v[0]);
    rank_costs_["ibm_wait_s"].push_back(v[1]);
    rank_costs_["markers_mean"].push_back(v[2]);
    rank_costs_["values_sent_per_exchange"].push_back(v[3]);
    rank_costs_["ibm_cpu_s"].push_back(v[4]);
  }
}

}  // namespace aggflow::lbm::ibm
