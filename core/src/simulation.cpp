#include "aggflow/simulation.hpp"

#include "aggflow/build_info.hpp"
#include "aggflow/error.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>

namespace aggflow {

std::atomic<bool>& Simulation::interrupt_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}

Simulation::Simulation(RunConfig cfg, Registries& reg, std::filesystem::path out_dir,
                       std::shared_ptr<spdlog::logger> log)
    : cfg_(std::move(cfg)), reg_(reg) {
  scene_.out_dir = std::move(out_dir);
  scene_.log = log ? std::move(log) : spdlog::default_logger();
  scene_.config_dir = std::filesystem::path(cfg_.file).parent_path();
}

Simulation::~Simulation() = default;

namespace {

template <class I>
std::unique_ptr<I> build(const Registry<I>& reg, const ComponentConfig& c, const Scene& scene,
                         std::vector<std::shared_ptr<void>>& libs) {
  const auto* info = reg.find(c.type);
  if (!info) throw ConfigError(c.mark.str(), reg.unknown_message(c.type));
  if (info->library) libs.push_back(info->library);  // objects from a plugin keep its library loaded
  try {
    return info->create(c.params, scene);
  } catch (const ConfigError&) {
    throw;
  } catch (const Error& e) {
    // A component that refuses its parameters: point at its block.
    throw ConfigError(c.mark.str(), fmt::format("{} '{}': {}", reg.interface_name(), c.type, e.what()));
  }
}

const ComponentConfig* tangential_model(const std::vector<ComponentConfig>& v) {
  // Study convention (docs/study.md): the interaction that declares both `k_t` and `d_max_rel` is the
  // tangential model whose (Ft)max = k_t d_max the study's F*t sets.
  for (const auto& c : v)
    if (c.params.has("k_t") && c.params.has("d_max_rel")) return &c;
  return nullptr;
}

}  // namespace

void Simulation::resolve_study() {
  Physics& ph = scene_.physics;
  const double rp = ph.particle_radius;
  const Params& st = cfg_.study;
  const bool ratios = st.has("ffp_max_N");
  study_json_ = nlohmann::json::object();
  if (ratios) {
    const double ffp = st.real("ffp_max_N"), fn = st.real("fn_ratio"), ft = st.real("ft_ratio");
    // (Ff/p)max = 120 pi mu gamma-dot Rp^2 (physics.md §6) -> gamma-dot.
    ph.shear_rate = ffp / (120.0 * std::numbers::pi * ph.fluid_viscosity * rp * rp);
    // Every cohesive law is linear in A_H at fixed N_Born, so (Fn)max per unit A_H fixes A_H.
    Scene unit = scene_;
    unit.physics.hamaker = 1.0;
    std::vector<std::shared_ptr<void>> libs;
    std::vector<std::unique_ptr<InteractionModel>> probe;
    unit.interactions.clear();
    for (const auto& c : cfg_.interactions) {
      probe.push_back(build(reg_.interactions, c, unit, libs));
      unit.interactions.push_back(probe.back().get());
    }
    const double fmax_per_hamaker = unit.max_attraction(rp, rp);
    if (!(fmax_per_hamaker > 0.0))
      throw ConfigError(cfg_.study.item("fn_ratio")->mark.str(),
                        "study.fn_ratio needs a cohesive interaction with a force barrier; the configured "
                        "interactions have no attraction");
    ph.hamaker = fn * ffp / fmax_per_hamaker;
    cfg_.particles.set("hamaker_J", ph.hamaker, ValueOrigin::Derived);
    cfg_.fluid.set("shear_rate_1_s", ph.shear_rate, ValueOrigin::Derived);
    if (auto* tc = const_cast<ComponentConfig*>(tangential_model(cfg_.interactions))) {
      if (tc->params.given("k_t"))
        throw ConfigError(tc->params.item("k_t")->mark.str(),
                          "k_t is set both directly and through study.ft_ratio; give one of them");
      const double dmax = tc->params.real("d_max_rel") * 2.0 * rp;
      tc->params.set("k_t", ft * ffp / dmax, ValueOrigin::Derived);
    } else {
      scene_.notes.push_back("study.ft_ratio has no effect: no tangential model (k_t, d_max_rel) is configured");
    }
  }
  if (st.has("aggregate")) {
    if (cfg_.aggregate.params.has("reference")) {
      if (cfg_.aggregate.params.given("reference") && cfg_.aggregate.params.integer("reference") != st.integer("aggregate"))
        throw ConfigError(cfg_.aggregate.params.item("reference")->mark.str(),
                          "aggregate.reference and study.aggregate disagree; give one of them");
      cfg_.aggregate.params.set("reference", st.integer("aggregate"), ValueOrigin::Derived);
    } else {
      std::string note = fmt::format("study.aggregate = {} is ignored: aggregate.type '{}' does not take a reference",
                                     st.integer("aggregate"), cfg_.aggregate.type);
      scene_.log->info("{}", note);
      scene_.notes.push_back(note);
    }
  }
}

void Simulation::setup() {
  if (set_up_) return;
  const auto t0 = std::chrono::steady_clock::now();
  if (long long th = cfg_.run.integer("threads"); th > 0) omp_set_num_threads(static_cast<int>(th));
  scene_.threads = omp_get_max_threads();
  scene_.seed = static_cast<unsigned long long>(cfg_.run.integer("seed"));
  Physics& ph = scene_.physics;
  ph.particle_radius = cfg_.particles.real("radius_m");
  ph.particle_density = cfg_.particles.real("density_kg_m3");
  ph.hamaker = cfg_.particles.real("hamaker_J");
  ph.fluid_viscosity = cfg_.fluid.real("viscosity_Pa_s");
  ph.fluid_density = cfg_.fluid.real("density_kg_m3");
  ph.shear_rate = cfg_.fluid.real("shear_rate_1_s");
  resolve_study();
  clock_.shear_rate = ph.shear_rate;
  clock_.dt = scene_.dt = cfg_.run.real("dt_s");

  double duration = 0.0;
  if (cfg_.run.has("duration_s")) {
    duration = cfg_.run.real("duration_s");
  } else {
    const double strain = cfg_.run.real("duration_strain");
    if (strain > 0.0 && ph.shear_rate <= 0.0)
      throw ConfigError(cfg_.run.item("duration_strain")->mark.str(),
                        "run.duration_strain needs a shear rate > 0; give run.duration_s instead");
    duration = strain > 0.0 ? strain / ph.shear_rate : 0.0;
  }
  // Provisional until the stability bound is known (run.dt_fraction_of_bound).
  scene_.end_time = duration;

  for (const auto& c : cfg_.interactions) {
    interactions_.push_back(build(reg_.interactions, c, scene_, libs_));
    scene_.interactions.push_back(interactions_.back().get());
  }
  flow_ = build(reg_.flows, cfg_.flow, scene_, libs_);
  integrator_ = build(reg_.integrators, cfg_.integrator, scene_, libs_);
  generator_ = build(reg_.generators, cfg_.aggregate, scene_, libs_);
  state_ = generator_->generate(scene_);

  // Contact history only for models that need it (skip what the scene does not need).
  for (auto& m : interactions_)
    if (std::size_t w = m->history_width(); w > 0) m->bind_history(history_.reserve(w));
  if (history_.width() == 0) scene_.notes.push_back("no contact history: no interaction keeps per-pair state");
  double rmax = ph.particle_radius;
  for (double r : state_.radius) rmax = std::max(rmax, r);
  neighbors_.configure(scene_.cutoff_gap(rmax, rmax), cfg_.neighbors.real("skin_rel") * ph.particle_radius);
  if (interactions_.empty()) scene_.notes.push_back("no pair interactions: no neighbour list is built");

  for (auto& m : interactions_) {
    m->setup(scene_, state_);
    if (m->hooks() & kHookForce) force_interactions_.push_back(m.get());
  }
  flow_->setup(scene_, state_);

  // Stability bound of the chosen integrator for the stiffest pair it will meet (docs/integrators.md).
  StabilityInput in;
  in.mass = ph.particle_mass();
  in.inertia = 0.4 * in.mass * ph.particle_radius * ph.particle_radius;
  for (std::size_t i = 0; i < state_.size(); ++i) {
    in.mass = std::min(in.mass, state_.mass[i]);
    in.inertia = std::min(in.inertia, state_.inertia[i]);
  }
  in.drag = flow_->drag_coefficient(ph.particle_radius);
  in.rotational_drag = flow_->rotational_drag_coefficient(ph.particle_radius);
  in.max_neighbors = 1;
  neighbors_.update(state_, history_, true);
  if (!interactions_.empty() && state_.size() >= 2) {  // no pairs, no pair stiffness
    const double rp = ph.particle_radius;
    const double r0 = scene_.contact_distance(rp, rp);
    const double fmax = scene_.max_attraction(rp, rp);
    // Stiffest point a bonded pair reaches: the wall compressed by a force equal to the barrier.
    double lo = 2 * rp + 1e-7 * (r0 - 2 * rp), hi = r0;
    for (int it = 0; it < 200; ++it) {
      double m = 0.5 * (lo + hi);
      (scene_.normal_force(m, rp, rp) > fmax ? lo : hi) = m;
    }
    const double rc = 0.5 * (lo + hi), h = 1e-4 * (r0 - 2 * rp);
    in.normal_stiffness = std::fabs(scene_.normal_force(rc + h, rp, rp) - scene_.normal_force(rc - h, rp, rp)) / (2 * h);
    for (const auto& m : interactions_) in.tangential_stiffness += m->tangential_stiffness();
    // Largest number of bonds on one particle in the initial state (surface gap below twice the
    // equilibrium gap): the bond network's fastest mode scales with it.
    std::vector<int> degree(state_.size(), 0);
    const double bond = 2.0 * (r0 - 2 * rp);
    for (const auto& p : neighbors_.pairs())
      if ((state_.x[p.j] - state_.x[p.i]).norm() - state_.radius[p.i] - state_.radius[p.j] < bond)
        ++degree[p.i], ++degree[p.j];
    for (int d : degree) in.max_neighbors = std::max(in.max_neighbors, d);
    if (degree.empty()) in.max_neighbors = 1;
    study_json_["equilibrium_gap_m"] = r0 - 2 * rp;
    study_json_["fn_max_N"] = fmax;
  }
  stable_dt_ = integrator_->max_stable_dt(in, stable_dt_why_);
  if (cfg_.run.has("dt_fraction_of_bound")) {
    if (!std::isfinite(stable_dt_))
      throw ConfigError(cfg_.run.item("dt_fraction_of_bound")->mark.str(),
                        "run.dt_fraction_of_bound needs a finite stability bound (" + stable_dt_why_ + "); give run.dt_s");
    clock_.dt = scene_.dt = cfg_.run.real("dt_fraction_of_bound") * stable_dt_;
    cfg_.run.set("dt_s", clock_.dt, ValueOrigin::Derived);
  }
  end_step_ = static_cast<long long>(std::ceil(duration / clock_.dt - 1e-9));
  scene_.end_time = static_cast<double>(end_step_) * clock_.dt;
  if (clock_.dt > stable_dt_ && !cfg_.run.boolean("accept_unstable_dt"))
    throw ConfigError(cfg_.run.item("dt_s")->mark.str(),
                      fmt::format("run.dt_s = {:g} s exceeds the stability bound of integrator '{}': dt < {:g} s ({}); "
                                  "lower run.dt_s or set run.accept_unstable_dt: true",
                                  clock_.dt, cfg_.integrator.type, stable_dt_, stable_dt_why_));
  if (clock_.dt > stable_dt_)
    scene_.log->warn("run.dt_s = {:g} s exceeds the stability bound {:g} s ({}); accepted by run.accept_unstable_dt",
                     clock_.dt, stable_dt_, stable_dt_why_);

  const double rp = ph.particle_radius;
  study_json_["hamaker_J"] = ph.hamaker;
  study_json_["shear_rate_1_s"] = ph.shear_rate;
  const double ffp = 120.0 * std::numbers::pi * ph.fluid_viscosity * ph.shear_rate * rp * rp;
  study_json_["ffp_max_N"] = ffp;
  if (const auto* tc = tangential_model(cfg_.interactions)) {
    const double ftmax = tc->params.real("k_t") * tc->params.real("d_max_rel") * 2.0 * rp;
    study_json_["k_t_N_m"] = tc->params.real("k_t");
    study_json_["d_max_m"] = tc->params.real("d_max_rel") * 2.0 * rp;
    study_json_["ft_max_N"] = ftmax;
    if (ffp > 0) study_json_["ft_ratio"] = ftmax / ffp;
  }
  if (study_json_.contains("fn_max_N") && ffp > 0) study_json_["fn_ratio"] = study_json_["fn_max_N"].get<double>() / ffp;
  if (cfg_.study.has("aggregate")) study_json_["aggregate"] = cfg_.study.integer("aggregate");

  // Sampling: observables and timeseries rows share one interval.
  sample_every_ = cfg_.run.has("sample_interval_s")
                      ? std::max<long long>(1, std::llround(cfg_.run.real("sample_interval_s") / clock_.dt))
                      : scene_.strain_interval_steps(cfg_.run.real("sample_interval_strain"));

  for (const auto& c : cfg_.observables) {
    observables_.push_back(build(reg_.observables, c, scene_, libs_));
    observables_.back()->setup(scene_, state_, clock_);
    if (observables_.back()->hooks() & kHookSample) samplers_.push_back(observables_.back().get());
  }
  if (dry_) {
    set_up_ = true;
    return;
  }
  std::error_code ec;
  std::filesystem::create_directories(scene_.out_dir, ec);
  if (ec) throw IoError(fmt::format("cannot create output directory '{}': {}", scene_.out_dir.string(), ec.message()));
  const nlohmann::json resolved = cfg_.resolved();
  for (const auto& c : cfg_.outputs) {
    outputs_.push_back(build(reg_.outputs, c, scene_, libs_));
    outputs_.back()->open(scene_, state_, resolved);
  }

  const auto ts_path = scene_.out_dir / "timeseries.csv";
  timeseries_ = std::make_unique<std::ofstream>(ts_path);
  if (!*timeseries_) throw IoError("cannot write " + ts_path.string());
  *timeseries_ << "time_s,strain";
  for (auto* o : samplers_)
    for (const auto& col : o->columns()) *timeseries_ << ',' << col;
  *timeseries_ << '\n';

  neighbors_.update(state_, history_, true);
  setup_wall_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  auto& log = *scene_.log;
  log.info("aggflow {} | threads {} | {} particles | dt {:g} s | {} steps to t = {:g} s (strain {:g})",
           AGGFLOW_VERSION_STRING, scene_.threads, state_.size(), clock_.dt, end_step_, scene_.end_time,
           scene_.end_time * ph.shear_rate);
  std::string inter;
  for (const auto& c : cfg_.interactions) inter += (inter.empty() ? "" : ", ") + c.type;
  log.info("components: aggregate {} | interactions [{}] | flow {} | integrator {} (stable dt < {:g} s: {})",
           cfg_.aggregate.type, inter, cfg_.flow.type, cfg_.integrator.type, stable_dt_, stable_dt_why_);
  log.info("physics: Rp {:g} m | A_H {:g} J | gamma-dot {:g} 1/s | (Ff/p)max {:g} N{}", rp, ph.hamaker, ph.shear_rate,
           ffp,
           study_json_.contains("fn_max_N")
               ? fmt::format(" | (Fn)max {:g} N", study_json_["fn_max_N"].get<double>())
               : std::string());
  for (const auto& n : scene_.notes) log.info("note: {}", n);
  set_up_ = true;
}

void Simulation::check_buildable() {
  dry_ = true;
  setup();
}

void Simulation::compute_forces() {
  acc_.reset(state_.size());
  if (!force_interactions_.empty()) {
    neighbors_.update(state_, history_);
    PairView pv{neighbors_.pairs(), history_};
    for (auto* m : force_interactions_) m->add_forces(state_, pv, acc_, clock_);
  }
  if (flow_->hooks() & kHookForce) flow_->add_forces(state_, acc_, clock_);
}

void Simulation::step() {
  compute_forces();
  integrator_->step(state_, acc_, clock_.dt);
  ++clock_.step;
  clock_.time = static_cast<double>(clock_.step) * clock_.dt;
  if (flow_->hooks() & kHookPostIntegrate) flow_->post_integrate(state_, clock_);
}

void Simulation::check_state() const {
  // One finiteness test of a sum (x - x is 0 for finite x, NaN for NaN or Inf); the detailed loop
  // runs only when it fails (docs/benchmarks-dem.md).
  double z = 0.0;
  for (std::size_t i = 0; i < state_.size(); ++i)
    z += (state_.x[i] - state_.x[i]).sum() + (state_.v[i] - state_.v[i]).sum() + (state_.omega[i] - state_.omega[i]).sum();
  for (std::size_t i = 0; z != 0.0 && i < state_.size(); ++i) {
    if (!state_.x[i].allFinite() || !state_.v[i].allFinite() || !state_.omega[i].allFinite()) {
      const Eigen::Vector3d f = i < acc_.size() ? acc_.gamma[i] : Eigen::Vector3d::Zero();
      throw NumericalError(fmt::format(
          "step {} (t = {:g} s): particle {} has a non-finite state (x = [{:g}, {:g}, {:g}] m, v = [{:g}, {:g}, {:g}] "
          "m/s); force on it at this step: [{:g}, {:g}, {:g}] N; the step is probably above the stability bound "
          "({:g} s: {})",
          clock_.step, clock_.time, i, state_.x[i].x(), state_.x[i].y(), state_.x[i].z(), state_.v[i].x(),
          state_.v[i].y(), state_.v[i].z(), f.x(), f.y(), f.z(), stable_dt_, stable_dt_why_));
    }
  }
  // Overlap of the solid spheres: beyond the Born wall, where no cohesive model is valid.
  if (interactions_.empty()) return;
  for (const auto& p : neighbors_.pairs()) {
    const double c = state_.radius[p.i] + state_.radius[p.j];
    if ((state_.x[p.j] - state_.x[p.i]).squaredNorm() <= c * c) {
      const double r = (state_.x[p.j] - state_.x[p.i]).norm();
      const Eigen::Vector3d f = p.j < acc_.size() ? acc_.gamma[p.j] : Eigen::Vector3d::Zero();
      throw NumericalError(fmt::format(
          "step {} (t = {:g} s): particles {} and {} overlap (surface gap {:g} m < 0), beyond the Born wall where the "
          "interaction models are not valid; force on {}: [{:g}, {:g}, {:g}] N; lower run.dt_s (stability bound "
          "{:g} s: {})",
          clock_.step, clock_.time, p.i, p.j, r - state_.radius[p.i] - state_.radius[p.j], p.j, f.x(), f.y(), f.z(),
          stable_dt_, stable_dt_why_));
    }
  }
}

void Simulation::write_timeseries_row() {
  std::vector<double> row;
  for (auto* o : samplers_) o->values(row);
  auto& ts = *timeseries_;
  ts << fmt::format("{:.10g},{:.10g}", clock_.time, clock_.strain());
  for (double v : row) ts << ',' << (std::isfinite(v) ? fmt::format("{:.10g}", v) : std::string("nan"));
  ts << '\n';
  ts.flush();
}

nlohmann::json Simulation::make_summary(const std::string& status, const std::string& message, double wall_s) {
  nlohmann::json j;
  j["aggflow_version"] = AGGFLOW_VERSION_STRING;
  j["status"] = status;
  if (!message.empty()) j["message"] = message;
  j["n_particles"] = state_.size();
  for (auto& o : observables_) o->summary(j);
  j["steps"] = clock_.step;
  j["simulated_time_s"] = clock_.time;
  j["strain"] = clock_.strain();
  j["wall_time_s"] = wall_s;
  j["setup_wall_time_s"] = setup_wall_s_;
  j["time_per_step_s"] = clock_.step > 0 ? (wall_s - setup_wall_s_) / static_cast<double>(clock_.step) : 0.0;
  j["threads"] = scene_.threads;
  j["dt_s"] = clock_.dt;
  j["stability"] = {{"max_stable_dt_s", stable_dt_}, {"bound", stable_dt_why_}};
  j["study"] = study_json_;
  j["neighbors"] = {{"pairs", neighbors_.pairs().size()}, {"rebuilds", neighbors_.rebuilds()},
                    {"cutoff_gap_m", neighbors_.cutoff_gap()}, {"skin_m", neighbors_.skin()}};
  j["notes"] = scene_.notes;
  for (auto& m : interactions_) m->summary(j);
  if (flow_) flow_->summary(j);
  if (generator_) generator_->summary(j);
  for (auto& o : outputs_) o->summary(j);
  j["config"] = cfg_.resolved();
  return j;
}

RunResult Simulation::run() {
  const auto t0 = std::chrono::steady_clock::now();
  RunResult res;
  std::exception_ptr err;
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  try {
    setup();
    const long long check_every = cfg_.run.integer("check_interval");
    const double progress_s = cfg_.run.real("progress_interval_s");
    double next_progress = progress_s;
    auto sample = [&] {
      for (auto* o : samplers_) o->sample(state_, clock_);
      write_timeseries_row();
    };
    auto write_outputs = [&](bool final_frame) {
      PairView pv{neighbors_.pairs(), history_};
      for (auto& o : outputs_)
        if (final_frame || clock_.step % o->interval() == 0) o->write(state_, clock_, pv);
    };
    check_state();
    sample();
    write_outputs(false);
    res.status = "completed";
    while (clock_.step < end_step_) {
      step();
      if (clock_.step % check_every == 0) check_state();
      bool stop = false;
      if (clock_.step % sample_every_ == 0 || clock_.step == end_step_) {
        sample();
        for (auto* o : samplers_) stop = stop || o->stop_requested();
      }
      write_outputs(false);
      if (progress_s > 0 && (clock_.step & 1023) == 0 && wall() > next_progress) {
        const double rate = static_cast<double>(clock_.step) / std::max(1e-9, wall() - setup_wall_s_);
        scene_.log->info("step {}/{} ({:.1f} %) | strain {:.4g} | {:.3g} steps/s | ETA {:.0f} s", clock_.step, end_step_,
                         100.0 * double(clock_.step) / double(end_step_), clock_.strain(), rate,
                         double(end_step_ - clock_.step) / rate);
        next_progress = wall() + progress_s;
      }
      if (stop) {
        res.status = "stopped";
        res.message = "an observable asked to stop (e.g. breakage with stop_on_breakage)";
        break;
      }
      if (interrupt_flag().load(std::memory_order_relaxed)) {
        res.status = "interrupted";
        res.message = fmt::format("interrupted at step {}", clock_.step);
        break;
      }
    }
    if (clock_.step % sample_every_ != 0 && clock_.step != end_step_) sample();
    write_outputs(true);
  } catch (const NumericalError& e) {
    res.status = "unstable";
    res.message = e.what();
    err = std::current_exception();
  } catch (const ConfigError& e) {
    res.status = "invalid";
    res.message = e.what();
    err = std::current_exception();
  } catch (const std::exception& e) {
    res.status = "failed";
    res.message = e.what();
    err = std::current_exception();
  }
  // Whatever happened, keep what was written: close outputs and write the summary.
  for (auto& o : outputs_) {
    try {
      o->finish();
    } catch (const std::exception& e) {
      scene_.log->error("closing an output failed: {}", e.what());
    }
  }
  if (flow_) flow_->finish();
  if (timeseries_) timeseries_->flush();
  res.summary = make_summary(res.status, res.message, wall());
  if (set_up_ || std::filesystem::exists(scene_.out_dir)) {
    // Written to a temporary name and renamed: a summary.json that exists is always complete
    // (sweeps rely on it to know that a case finished).
    const auto final_path = scene_.out_dir / "summary.json", tmp = scene_.out_dir / "summary.json.tmp";
    {
      std::ofstream f(tmp);
      f << res.summary.dump(2) << '\n';
      if (!f) scene_.log->error("cannot write {}", tmp.string());
    }
    std::error_code ec;
    std::filesystem::rename(tmp, final_path, ec);
    if (ec) scene_.log->error("cannot write {}: {}", final_path.string(), ec.message());
  }
  if (err) std::rethrow_exception(err);
  return res;
}

}  // namespace aggflow
