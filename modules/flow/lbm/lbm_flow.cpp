#include "modules/flow/lbm/lbm_flow.hpp"

#include "aggflow/error.hpp"
#include "modules/flow/lbm/lattice_registry.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <numbers>

namespace aggflow::lbm {

namespace {
/// The `field_region` (lo, hi node indices; empty: the whole grid), checked against the grid.
Region field_region(const Params& p, const Grid& grid) {
  Region r;
  r.hi = {grid.nx, grid.ny, grid.nz};
  const auto& fr = p.real_list("field_region");
  if (fr.size() != 6) return r;
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = static_cast<int>(fr[a]);
    r.hi[a] = static_cast<int>(fr[3 + a]);
  }
  const int n[3] = {grid.nx, grid.ny, grid.nz};
  for (int a = 0; a < 3; ++a)
    if (r.lo[a] < 0 || r.hi[a] > n[a] || r.lo[a] >= r.hi[a])
      throw ConfigError(p.item("field_region")->mark.str(),
                        fmt::format("flow.field_region must lie inside the {} x {} x {} grid with lo < hi", n[0], n[1], n[2]));
  return r;
}
}  // namespace

void LbmFlow::declare(ParamDecl& d) {
  d.integer("nx", 0, "lattice nodes along x (0: domain_rp.x * resolution)").non_negative();
  d.integer("ny", 0, "lattice nodes along y (0: from domain_rp)").non_negative();
  d.integer("nz", 0, "lattice nodes along z, wall to wall (0: from domain_rp)").non_negative();
  d.vector3("domain_rp", Eigen::Vector3d(40, 40, 40), "Rp", "domain size in particle radii (used where n* = 0)");
  d.real("resolution", 5.0, "1", "lattice nodes per particle radius (dx = Rp / resolution) when dx_m is absent").positive();
  d.real_optional("dx_m", "m", "lattice spacing (overrides resolution)").positive();
  d.real_optional("tau", "1", "relaxation time; sets the lattice step dt = (tau - 1/2) dx^2 / (3 nu), rounded to a "
                              "whole number of DEM steps (exclusive with dt_s; neither: one DEM step)").positive();
  d.real_optional("dt_s", "s", "lattice time step, rounded to a whole number of DEM steps (exclusive with tau)").positive();
  d.string("collision", "eggels_somers", "collision operator (a plugin may register another: docs/lbm.md)")
      .choices_from([] { return collision_operators().names(); });
  d.real("trt_magic", 3.0 / 16.0, "1", "TRT magic parameter Lambda (3/16: half-way walls exact for Poiseuille)").positive();
  d.string("precision", "double", "population storage: double, single (deviation from the rest weights), "
                                  "half (the deviation in 16 bits, scaled; arithmetic in single; docs/lbm.md for "
                                  "its accuracy), single_naive (f itself, only to show why not)")
      .choices({"double", "single", "half", "single_naive"});
  d.string("streaming", "aa", "streaming scheme of the sweep: aa (in place on one lattice, the AA pattern: half the "
                              "memory, no write-allocate traffic), two_lattice (push into a second lattice); the same "
                              "populations bit for bit (docs/lbm.md, \"Streaming\")")
      .choices({"aa", "two_lattice"});
  d.string("boundary", "walls", "z boundaries: walls (moving walls at +-U = +-gamma-dot H/2), stress (shear stress "
                                "imposed as a force in the boundary layers, free-slip planes), periodic (a plugin may "
                                "register another)")
      .choices_from([] { return lattice_boundaries().names(); });
  d.vector3("body_force_N_m3", Eigen::Vector3d::Zero(), "N/m^3", "uniform body-force density (e.g. Poiseuille)");
  d.string("initial", "shear", "initial fluid state: shear (the undisturbed flow), rest, taylor_green")
      .choices({"shear", "rest", "taylor_green"});
  d.real("tg_amplitude", 1e-3, "1", "lattice velocity amplitude of the taylor_green initial state").positive();
  d.real("tau_min", 0.505, "1", "refuse tau below this bound (stability, velocity headroom)").min(0.5, true);
  d.real("mach_max", 0.1, "1", "refuse a lattice Mach number above this bound (at start and while running)").positive();
  d.real("mass_drift_max", 1e-8, "1", "warn when the relative mass drift exceeds this").positive();
  d.integer("check_interval", 100, "lattice steps between NaN/Mach checks and drift monitoring").min(1);
  d.integer("field_interval", 0, "lattice steps between fluid field frames (0: none)").non_negative();
  d.real_list("field_region", {}, "1", "sub-region of nodes written [x0, y0, z0, x1, y1, z1], half-open (empty: all)");
  d.string("field_file", "fluid", "base name of the field output (<name>.h5, <name>.xdmf in the run directory)");
  d.string("validation", "none", "analytic validation case written to summary.json")
      .choices({"none", "couette", "taylor_green", "poiseuille"});
  d.real_optional("validation_tolerance", "1", "tolerance of the validation case (default per case)").positive();
  d.integer("threads", 0, "OpenMP threads of the lattice sweep (0: the run's threads)").non_negative();
  d.real_list("slab_rows", {}, "1", "under mpirun: the lattice rows along y each rank holds, one entry per rank, "
                                    "summing to ny (empty: as equal as possible; docs/lbm.md)");
}

LbmFlow::LbmFlow(const Params& p, const Scene& scene) : p_(p), phys_(scene.physics), log_(scene.log) {
  if (p_.given("tau") && p_.given("dt_s"))
    throw ConfigError(p_.item("dt_s")->mark.str(), "flow.tau and flow.dt_s are exclusive: give one of them");
  validation_ = p_.str("validation");
  boundary_ = lattice_boundaries().get(p_.str("boundary")).boundary;
  if (p_.has("field_region") && !p_.real_list("field_region").empty() && p_.real_list("field_region").size() != 6)
    throw ConfigError(p_.item("field_region")->mark.str(), "flow.field_region needs 6 node indices [x0,y0,z0,x1,y1,z1]");
}

LbmFlow::~LbmFlow() = default;

void LbmFlow::setup(const Scene& scene, const ParticleState& /*s*/) {
  phys_ = scene.physics;
  log_ = scene.log;
  out_dir_ = scene.out_dir.empty() ? std::filesystem::path(".") : scene.out_dir;
  const double Rp = phys_.particle_radius;
  const double nu = phys_.fluid_viscosity / phys_.fluid_density;
  // grid and spacing
  double dx = p_.has("dx_m") ? p_.real("dx_m") : Rp / p_.real("resolution");
  Eigen::Vector3d dom = p_.vec3("domain_rp");
  auto n_of = [&](const char* key, int axis) {
    const double n = p_.integer(key) > 0 ? static_cast<double>(p_.integer(key)) : std::max(1.0, std::round(dom[axis] * Rp / dx));
    if (!(n <= 1e5))  // bounded before the lattice is sized from it (a huge value fails here, not in the allocation)
      throw ConfigError(p_.item(key)->mark.str(), fmt::format("lbm: {:g} lattice nodes along {} (flow.{}, or flow.domain_rp "
                                                              "and the spacing) is beyond 100000", n, "xyz"[axis], key));
    return static_cast<int>(n);
  };
  Grid grid{n_of("nx", 0), n_of("ny", 1), n_of("nz", 2)};
  if (const double gib = 2.0 * 19 * 8 * static_cast<double>(grid.cells()) / scene.comm->size() / 1073741824.0,
      have = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE)) / 1073741824.0;
      have > 0 && gib > have)
    throw ConfigError("flow", fmt::format("lbm: the {} x {} x {} lattice needs about {:.3g} GiB of populations, more than "
                                          "this machine's {:.3g} GiB", grid.nx, grid.ny, grid.nz, gib, have));
  // time step: lattice step = substeps DEM steps
  double dt_dem = scene.dt;
  double dt = p_.has("tau") ? dt_from_tau(p_.real("tau"), dx, nu) : (p_.has("dt_s") ? p_.real("dt_s") : dt_dem);
  if (!(dt > 0)) throw ConfigError("flow", "lbm: no time step: give flow.tau or flow.dt_s, or run.dt_s");
  long long sub = 1;
  if (dt_dem > 0) {
    sub = std::max<long long>(1, std::llround(dt / dt_dem));
    double dt_fit = static_cast<double>(sub) * dt_dem;
    if (std::abs(dt_fit - dt) > 1e-9 * dt && log_)
      log_->info("lbm: lattice step {:.6g} s rounded to {} DEM step(s) = {:.6g} s", dt, sub, dt_fit);
    dt = dt_fit;
  }
  units_.dx = dx;
  units_.dt = dt;
  units_.rho = phys_.fluid_density;
  units_.nu = nu;
  units_.substeps = sub;
  units_.nu_lat = nu * dt / (dx * dx);
  units_.tau = tau_from_dt(dt, dx, nu);
  units_.length = grid.nz * dx;
  units_.shear_rate_lat = phys_.shear_rate * dt;
  // largest expected velocity
  const double U = 0.5 * phys_.shear_rate * grid.nz * dx;  // walls at +-U
  wall_u_lat_ = units_.velocity_to_lattice(U);
  const ShearDrive drive{grid.nz, wall_u_lat_, units_.nu_lat * units_.shear_rate_lat};
  Eigen::Vector3d bf = p_.vec3("body_force_N_m3");
  std::array<double, 3> f_lat{units_.force_density_to_lattice(bf.x()), units_.force_density_to_lattice(bf.y()),
                              units_.force_density_to_lattice(bf.z())};
  double umax = boundary_->max_velocity(drive, f_lat[0], units_.nu_lat);
  if (p_.str("initial") == "taylor_green") umax = std::max(umax, p_.real("tg_amplitude"));
  units_.u_max_lat = umax;
  units_.mach = umax / std::sqrt(kCs2);
  units_.reynolds = units_.velocity_to_si(umax) * units_.length / nu;
  units_.particle_reynolds = phys_.shear_rate * Rp * Rp / nu;
  if (log_) log_->info("{}", units_.describe());
  if (log_)
    log_->info("lbm: grid {} x {} x {} ({} nodes), collision {}, precision {}, streaming {}, boundary {}", grid.nx,
               grid.ny, grid.nz, grid.cells(), p_.str("collision"), p_.str("precision"), p_.str("streaming"),
               p_.str("boundary"));
  // bounds
  const double tau_min = p_.real("tau_min"), mach_max = p_.real("mach_max");
  if (units_.tau < tau_min)
    throw NumericalError(fmt::format("lbm: tau = {:.6g} is below the bound tau_min = {:.6g} (flow.tau_min); increase "
                                     "the lattice step or decrease dx",
                                     units_.tau, tau_min));
  if (units_.mach > mach_max)
    throw NumericalError(fmt::format("lbm: Mach = {:.4g} is above the bound mach_max = {:.4g} (flow.mach_max); decrease "
                                     "the lattice step (tau) or the velocities",
                                     units_.mach, mach_max));
  // Half storage keeps 11 significant bits of each deviation: a flow that has to build up from rest
  // in small increments per step stalls short of its steady state (measured: the Couette and
  // Poiseuille start-ups 2.8 % and 4.1 % off; docs/lbm.md, "Precision").
  if (p_.str("precision") == "half") {
    if (validation_ == "couette" || validation_ == "poiseuille")
      throw ConfigError(p_.item("precision")->mark.str(),
                        fmt::format("lbm: precision 'half' cannot pass the {} validation: its steady profile is "
                                    "reached in increments below half's 11 significant bits (measured error {}, "
                                    "above any tolerance of the case); use precision 'single' or 'double' "
                                    "(docs/lbm.md)",
                                    validation_, validation_ == "couette" ? "2.8 %" : "4.1 %"));
    if (p_.str("initial") == "rest" && log_)
      log_->warn("lbm: precision 'half' with initial 'rest': a flow that builds up from rest stalls a few per cent "
                 "short of its steady state (Couette start-up 2.8 %, Poiseuille 4.1 %; the IBM drag and torque "
                 "cases within 0.1 % of double; docs/lbm.md, \"Precision\"); use 'single' where that matters");
  }
  // solver (the slabs after the units: the work of a slab may depend on them)
  const Slab slab = make_slab(*scene.comm, grid);
  SolverSpec spec;
  spec.grid = grid;
  spec.slab = slab;
  spec.collision = p_.str("collision");
  spec.precision = parse_precision(p_.str("precision"));
  spec.streaming = parse_streaming(p_.str("streaming"));
  spec.relax.omega = 1.0 / units_.tau;
  spec.relax.omega_minus = trt_omega_minus(spec.relax.omega, p_.real("trt_magic"));
  spec.boundary.kind = p_.str("boundary");
  spec.threads = p_.integer("threads") > 0 ? static_cast<int>(p_.integer("threads")) : scene.threads;
  solver_ = make_solver(spec);
  solver_->set_uniform_force(f_lat);
  boundary_->drive(*solver_, drive);
  // initial state
  const std::string init = p_.str("initial");
  const double gl = units_.shear_rate_lat;
  const double tgu = p_.real("tg_amplitude");
  solver_->initialize([&](int x, int y, int z) {
    NodeState n;
    if (init == "shear" && boundary_->drives_shear()) {
      n.u = {gl * z_centre(z, grid.nz), 0, 0};
      n.grad[2] = gl;
    } else if (init == "taylor_green") {
      n = taylor_green_state(x, y, grid.nx, grid.ny, tgu, units_.nu_lat);
    }
    return n;
  });
  initial_ = last_ = solver_->totals();
  check_interval_ = p_.integer("check_interval");
  field_interval_ = p_.integer("field_interval");
  planned_steps_ = scene.end_time > 0 ? static_cast<long long>(std::llround(scene.end_time / dt)) : 0;
  tg_every_ = std::max<long long>(1, planned_steps_ / 40);
  if (validation_ == "taylor_green" && grid.nx != grid.ny)
    throw ConfigError("flow", "lbm: the taylor_green validation needs nx = ny");
  if (field_interval_ > 0) field_region_ = field_region(p_, grid);
  if (log_) log_->info("lbm: {:.1f} MiB of populations{}", solver_->bytes() / 1048576.0, slab.comm ? " on each rank" : "");
}

Slab LbmFlow::make_slab(const Communicator& comm, const Grid& grid) {
  // Slabs along y: x and y are periodic, so no slab face is a boundary, and every rank keeps the z
  // walls and the shear forcing of its own rows.
  const int k = comm.size();
  const auto& rows = p_.real_list("slab_rows");
  if (k == 1) {
    if (!rows.empty() && rows.size() != 1)
      throw ConfigError(p_.item("slab_rows")->mark.str(), fmt::format("flow.slab_rows has {} entries; this run has 1 rank "
                                                                      "(started without mpirun)", rows.size()));
    return {};
  }
  std::vector<int> n(static_cast<std::size_t>(k));
  if (rows.empty()) {
    if (grid.ny < k)
      throw ConfigError("flow", fmt::format("lbm: {} lattice rows along y cannot be split over {} MPI ranks (each rank "
                                            "holds at least one row); use fewer ranks or a larger flow.ny", grid.ny, k));
    n = slab_work_ ? balanced_slabs(grid.ny, k, slab_work_(units_, grid)) : equal_slabs(grid.ny, k);
  } else {
    const std::string at = p_.item("slab_rows")->mark.str();
    if (static_cast<int>(rows.size()) != k)
      throw ConfigError(at, fmt::format("flow.slab_rows has {} entries; this run has {} MPI ranks (one entry per rank)",
                                        rows.size(), k));
    long long total = 0;
    for (int r = 0; r < k; ++r) {
      if (!(rows[r] >= 1) || rows[r] != std::floor(rows[r]))
        throw ConfigError(at, fmt::format("flow.slab_rows[{}] = {:g}: each entry is a whole number of rows >= 1", r, rows[r]));
      n[r] = static_cast<int>(rows[r]);
      total += n[r];
    }
    if (total != grid.ny)
      throw ConfigError(at, fmt::format("flow.slab_rows sums to {}; the lattice has ny = {} rows", total, grid.ny));
  }
  Slab s;
  s.comm = &comm;
  const int r = comm.rank();
  for (int q = 0; q < r; ++q) s.y_begin += n[q];
  s.y_end = s.y_begin + n[r];
  s.lower = (r + k - 1) % k;
  s.upper = (r + 1) % k;
  slab_rows_ = n;
  return s;
}

void LbmFlow::open_files(bool resume) {
  if (field_interval_ <= 0) return;
  if (solver_->comm().root())  // the fields are written once, by rank 0
    writer_ = std::make_unique<FieldWriter>(out_dir_, p_.str("field_file"), field_region_, solver_->grid(), units_,
                                            resume ? &saved_frames_ : nullptr);
  if (!resume) write_fields(0, 0.0);
}

std::vector<std::string> LbmFlow::files() const {
  if (field_interval_ <= 0 || (solver_ && !solver_->comm().root())) return {};
  return {p_.str("field_file") + ".h5", p_.str("field_file") + ".xdmf"};
}

void LbmFlow::begin_step(const ParticleState&, const Clock&) {
  // Without the immersed boundary the fluid is advanced alone, every `substeps` DEM steps.
  if (lattice_step_due()) lattice_step();
  ++calls_;
}

void LbmFlow::save(const StateArchive::Scope& a) const {
  a.put_int("calls", calls_);
  solver_->save(a.scope("lattice"));
  a.put("monitor", std::vector<double>{initial_.mass, initial_.momentum[0], initial_.momentum[1], initial_.momentum[2],
                                       last_.mass, last_.momentum[0], last_.momentum[1], last_.momentum[2], last_.max_u2,
                                       max_mass_drift_, max_momentum_drift_, max_u_lat_, warned_drift_ ? 1.0 : 0.0});
  a.put("timing", step_seconds_);  // wall clock: kept for the summary's MLUPS, not part of the physics
  a.put("taylor_green_fit", tg_fit_.samples());
  if (writer_) writer_->index().save(a.scope("fields"));
}

void LbmFlow::restore(const StateArchive::Scope& a) {
  calls_ = a.integer("calls");
  solver_->restore(a.scope("lattice"));
  const auto& m = a.doubles("monitor", 13);
  initial_.mass = m[0];
  initial_.momentum = {m[1], m[2], m[3]};
  last_.mass = m[4];
  last_.momentum = {m[5], m[6], m[7]};
  last_.max_u2 = m[8];
  max_mass_drift_ = m[9];
  max_momentum_drift_ = m[10];
  max_u_lat_ = m[11];
  warned_drift_ = m[12] != 0.0;
  step_seconds_ = a.real("timing");
  tg_fit_.set_samples(a.doubles("taylor_green_fit"));
  if (field_interval_ > 0 && solver_->comm().root()) saved_frames_ = FrameIndex::load(a.scope("fields"));
}

void LbmFlow::lattice_step() {
  if (validation_ == "taylor_green" && solver_->steps() % tg_every_ == 0 && solver_->steps() >= planned_steps_ / 10)
    tg_fit_.add(lattice_time(), rms_velocity(*solver_));
  auto t0 = std::chrono::steady_clock::now();
  solver_->step();
  step_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (solver_->steps() % check_interval_ == 0) check();
  if (field_interval_ > 0 && solver_->steps() % field_interval_ == 0) write_fields(solver_->steps(), lattice_time());
}

void LbmFlow::write_fields(long long step, double time_s) {
  // Rank 0 writes; split over ranks, the others send it their rows (fields() gathers them).
  if (writer_)
    writer_->write(*solver_, step, time_s);
  else if (solver_->split())
    solver_->send_fields(field_region_);
}

void LbmFlow::warmup_step() {
  solver_->step();
  if (solver_->steps() % check_interval_ == 0) check();
}

void LbmFlow::check() {
  last_ = solver_->totals();
  if (!last_.finite)
    throw NumericalError(fmt::format("lbm: NaN or Inf in the populations at lattice step {} (t = {:.6g} s)",
                                     solver_->steps(), lattice_time()));
  const double umax = std::sqrt(last_.max_u2);
  max_u_lat_ = std::max(max_u_lat_, umax);
  const double mach = umax / std::sqrt(kCs2);
  if (mach > p_.real("mach_max"))
    throw NumericalError(fmt::format("lbm: Mach = {:.4g} at lattice step {} is above the bound mach_max = {:.4g} "
                                     "(flow.mach_max)",
                                     mach, solver_->steps(), p_.real("mach_max")));
  const double drift = std::abs(last_.mass - initial_.mass) / initial_.mass;
  max_mass_drift_ = std::max(max_mass_drift_, drift);
  // Momentum is conserved only in a periodic box without forcing: there its drift is recorded
  // relative to mass x the largest expected velocity.
  const auto& F = solver_->uniform_force();
  if (boundary_->periodic_z() && F[0] == 0 && F[1] == 0 && F[2] == 0 && !solver_->has_force_field()) {
    double dp = 0;
    for (int a = 0; a < 3; ++a) dp = std::max(dp, std::abs(last_.momentum[a] - initial_.momentum[a]));
    max_momentum_drift_ = std::max(max_momentum_drift_, dp / (initial_.mass * std::max(units_.u_max_lat, 1e-300)));
  }
  if (drift > p_.real("mass_drift_max") && !warned_drift_ && log_) {
    log_->warn("lbm: relative mass drift {:.3g} above mass_drift_max = {:.3g} at step {}", drift,
               p_.real("mass_drift_max"), solver_->steps());
    warned_drift_ = true;
  }
  if (log_)
    log_->debug("lbm: step {} mass drift {:.3g} momentum ({:.4g}, {:.4g}, {:.4g}) max |u| {:.4g}", solver_->steps(),
                drift, last_.momentum[0], last_.momentum[1], last_.momentum[2], umax);
}

Eigen::Vector3d LbmFlow::undisturbed_velocity(const Eigen::Vector3d& x) const {
  return {phys_.shear_rate * x.z(), 0.0, 0.0};
}

Eigen::Vector3d LbmFlow::node_position(int x, int y, int z) const {
  const Grid& g = solver_->grid();
  return {(x + 0.5 - 0.5 * g.nx) * units_.dx, (y + 0.5 - 0.5 * g.ny) * units_.dx, (z + 0.5 - 0.5 * g.nz) * units_.dx};
}

nlohmann::json LbmFlow::validation_result() const {
  auto tol = [&](double def) { return p_.has("validation_tolerance") ? p_.real("validation_tolerance") : def; };
  const bool single = p_.str("precision") != "double";
  if (validation_ == "couette") {
    // stress boundary: the two forced layers lag by O(gamma-dot dx); the interior is compared
    const int skip = boundary_->forced_layers();
    double e = couette_error(*solver_, wall_u_lat_, skip);
    return validation_block("couette", skip ? "max |u - u_exact| / U_wall, interior layers" : "max |u - u_exact| / U_wall",
                            e, 0.0, e, tol(single ? 1e-5 : 1e-10));
  }
  if (validation_ == "poiseuille") {
    double g = solver_->uniform_force()[0];
    double e = poiseuille_error(*solver_, g, units_.nu_lat);
    return validation_block("poiseuille", "max |u - u_exact| / u_centre", e, 0.0, e, tol(1e-3));
  }
  if (validation_ == "taylor_green") {
    const double L = solver_->grid().nx * units_.dx, k = 2 * std::numbers::pi / L;
    const double ref = 2 * units_.nu * k * k;
    const double val = tg_fit_.size() >= 2 ? tg_fit_.rate() : std::nan("");
    const double err = std::abs(val - ref) / ref;
    return validation_block("taylor_green", "velocity decay rate (1/s)", val, ref, std::isfinite(err) ? err : 1e300, tol(0.01));
  }
  return nullptr;
}

void LbmFlow::summary(nlohmann::json& j) const {
  nlohmann::json b;
  if (solver_) {
    const Grid& g = solver_->grid();
    const double updates = static_cast<double>(g.cells()) * static_cast<double>(solver_->steps());
    b["units"] = units_.to_json();
    b["grid"] = {g.nx, g.ny, g.nz};
    b["collision"] = p_.str("collision");
    b["precision"] = p_.str("precision");
    b["streaming"] = p_.str("streaming");
    b["boundary"] = p_.str("boundary");
    b["lattice_steps"] = solver_->steps();
    b["memory_bytes"] = solver_->bytes();
    b["mass_drift_max"] = max_mass_drift_;
    if (boundary_->periodic_z()) b["momentum_drift_max"] = max_momentum_drift_;
    b["momentum"] = {last_.momentum[0], last_.momentum[1], last_.momentum[2]};
    b["max_u_lattice"] = max_u_lat_;
    b["field_frames"] = writer_ ? writer_->frames() : 0;
    j["lattice_updates"] = updates;
    j["mlups"] = step_seconds_ > 0 ? updates / step_seconds_ * 1e-6 : 0.0;
    if (solver_->split()) {
      // rank 0's step time (its sweep plus its wait for the halo) stands for every rank's
      const int k = solver_->comm().size();
      b["mpi"] = {{"ranks", k},
                  {"decomposition", "slabs along y"},
                  {"slab_rows", slab_rows_},
                  {"halo_bytes_per_step_per_rank", solver_->halo_bytes()},
                  {"halo_wait_s_rank0", solver_->comm().exchange_seconds()},
                  {"step_s_rank0", step_seconds_},
                  {"mlups_per_rank", step_seconds_ > 0 ? updates / step_seconds_ * 1e-6 / k : 0.0}};
    }
    if (validation_ != "none") j["validation"] = validation_result();
  }
  j["lbm"] = b;
}

void LbmFlow::finish() {
  if (solver_ && solver_->steps() % check_interval_ != 0) {
    try {
      check();
    } catch (const NumericalError& e) {
      if (log_) log_->error("{}", e.what());
    }
  }
}

}  // namespace aggflow::lbm
