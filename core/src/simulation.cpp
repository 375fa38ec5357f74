#include "aggflow/simulation.hpp"

#include "aggflow/build_info.hpp"
#include "aggflow/error.hpp"
#include "aggflow/files.hpp"
#include "aggflow/history_state.hpp"
#include "aggflow/plugin.hpp"
#include "aggflow/stability.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>

namespace aggflow {

namespace fs = std::filesystem;

std::atomic<bool>& Simulation::interrupt_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}

Simulation::Simulation(RunConfig cfg, Registries& reg, fs::path out_dir, std::shared_ptr<spdlog::logger> log)
    : cfg_(std::move(cfg)), reg_(reg) {
  scene_.out_dir = std::move(out_dir);
  scene_.log = log ? std::move(log) : spdlog::default_logger();
  scene_.config_dir = fs::path(cfg_.file).parent_path();
}

Simulation::~Simulation() = default;

void Simulation::build() {
  if (built_) return;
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
  scene_.run = &cfg_.run;
  for (const auto& r : reg_.resolvers) r.resolve(cfg_, scene_, reg_);
  Clock& clock = system_.clock();
  clock.shear_rate = ph.shear_rate;
  clock.dt = scene_.dt = cfg_.run.real("dt_s");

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
    interactions_.push_back(build_component(reg_.interactions, c, scene_, libs_));
    scene_.interactions.push_back(interactions_.back().get());
  }
  flow_ = build_component(reg_.flows, cfg_.flow, scene_, libs_);
  integrator_ = build_component(reg_.integrators, cfg_.integrator, scene_, libs_);
  scene_.integrator = integrator_.get();
  check_history_forms(*integrator_, cfg_.integrator.type, scene_.interactions, cfg_.interactions);
  if (const double d = integrator_->default_dt(scene_); d > 0.0 && !cfg_.run.given("dt_s") && !cfg_.run.has("dt_fraction_of_bound")) {
    clock.dt = scene_.dt = d;
    cfg_.run.set("dt_s", d, ValueOrigin::Derived);
  }
  generator_ = build_component(reg_.generators, cfg_.aggregate, scene_, libs_);
  ParticleState& state = system_.state();
  state = generator_->generate(scene_);

  // Contact history only for models that need it (skip what the scene does not need).
  ContactHistory& history = system_.history();
  for (auto& m : interactions_)
    if (std::size_t w = m->history_width(); w > 0) m->bind_history(history.reserve(w));
  if (history.width() == 0) scene_.notes.push_back("no contact history: no interaction keeps per-pair state");
  double rmax = ph.particle_radius;
  for (double r : state.radius) rmax = std::max(rmax, r);
  NeighborList& neighbors = system_.neighbors();
  neighbors.configure(scene_.cutoff_gap(rmax, rmax), cfg_.neighbors.real("skin_rel") * ph.particle_radius);
  if (interactions_.empty()) scene_.notes.push_back("no pair interactions: no neighbour list is built");

  for (auto& m : interactions_) m->setup(scene_, state);
  flow_->setup(scene_, state);
  neighbors.update(state, history, true);
  std::vector<InteractionModel*> raw;
  for (auto& m : interactions_) raw.push_back(m.get());
  system_.attach(std::move(raw), flow_.get(), integrator_.get());

  // Stability bound of the chosen integrator for the stiffest pair it will meet (docs/integrators.md).
  bonds_json_ = nlohmann::json::object();
  const StabilityInput in = stability_input(scene_, state, neighbors.pairs(), *flow_, bonds_json_);
  stable_dt_ = integrator_->max_stable_dt(in, stable_dt_why_);
  if (cfg_.run.has("dt_fraction_of_bound")) {
    if (!std::isfinite(stable_dt_))
      throw ConfigError(cfg_.run.item("dt_fraction_of_bound")->mark.str(),
                        "run.dt_fraction_of_bound needs a finite stability bound (" + stable_dt_why_ + "); give run.dt_s");
    clock.dt = scene_.dt = cfg_.run.real("dt_fraction_of_bound") * stable_dt_;
    cfg_.run.set("dt_s", clock.dt, ValueOrigin::Derived);
  }
  end_step_ = static_cast<long long>(std::ceil(duration / clock.dt - 1e-9));
  scene_.end_time = static_cast<double>(end_step_) * clock.dt;
  if (clock.dt > stable_dt_ && !cfg_.run.boolean("accept_unstable_dt"))
    throw ConfigError(cfg_.run.item("dt_s")->mark.str(),
                      fmt::format("run.dt_s = {:g} s exceeds the stability bound of integrator '{}': dt < {:g} s ({}); "
                                  "lower run.dt_s or set run.accept_unstable_dt: true",
                                  clock.dt, cfg_.integrator.type, stable_dt_, stable_dt_why_));
  if (clock.dt > stable_dt_)
    scene_.log->warn("run.dt_s = {:g} s exceeds the stability bound {:g} s ({}); accepted by run.accept_unstable_dt",
                     clock.dt, stable_dt_, stable_dt_why_);

  block_reports_ = nlohmann::json::object();
  for (const auto& r : reg_.resolvers)
    if (r.report) block_reports_[r.name] = r.report(cfg_, scene_, reg_, bonds_json_);

  // Sampling: observables and timeseries rows share one interval.
  sample_every_ = cfg_.run.has("sample_interval_s")
                      ? std::max<long long>(1, std::llround(cfg_.run.real("sample_interval_s") / clock.dt))
                      : scene_.strain_interval_steps(cfg_.run.real("sample_interval_strain"));
  // Checkpoints: at a strain (or time) interval, and on SIGINT/SIGTERM.
  checkpoint_every_ = 0;
  if (cfg_.run.has("checkpoint_interval_s"))
    checkpoint_every_ = std::max<long long>(1, std::llround(cfg_.run.real("checkpoint_interval_s") / clock.dt));
  else if (const double cs = cfg_.run.real("checkpoint_interval_strain"); cs > 0.0 && ph.shear_rate > 0.0)
    checkpoint_every_ = scene_.strain_interval_steps(cs);

  for (const auto& c : cfg_.observables) {
    observables_.push_back(build_component(reg_.observables, c, scene_, libs_));
    observables_.back()->setup(scene_, state, clock);
    if (observables_.back()->hooks() & kHookSample) samplers_.push_back(observables_.back().get());
  }
  // The outputs write the run's files: rank 0's (the other ranks replicate the particles).
  if (!replica())
    for (const auto& c : cfg_.outputs) outputs_.push_back(build_component(reg_.outputs, c, scene_, libs_));
  setup_wall_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  built_ = true;
}

void Simulation::open_outputs(bool resume) {
  std::error_code ec;
  fs::create_directories(scene_.out_dir, ec);
  if (ec) throw IoError(fmt::format("cannot create output directory '{}': {}", scene_.out_dir.string(), ec.message()));
  flow_->open_files(resume);  // on every rank: a split lattice gathers its fields on rank 0
  if (replica()) return;
  std::filesystem::remove(scene_.out_dir / "summary.json", ec);  // this run's summary or none, never an older one
  const nlohmann::json resolved = cfg_.resolved();
  for (auto& o : outputs_) o->open(scene_, system_.state(), resolved, resume);

  // Continued after a resume (setup_resume has cut it back to its length at the checkpoint).
  timeseries_ = std::make_unique<AppendFile>(scene_.out_dir / "timeseries.csv", resume);
  if (!resume) {
    std::string header = "time_s,strain";
    for (auto* o : samplers_)
      for (const auto& col : o->columns()) header += ',' + col;
    timeseries_->append(header + '\n');
  }
}

void Simulation::setup() {
  if (set_up_) return;
  build();
  open_outputs(false);
  set_up_ = true;

  const Physics& ph = scene_.physics;
  const Clock& clock = system_.clock();
  auto& log = *scene_.log;
  log.info("aggflow {} | threads {} | {} particles | dt {:g} s | {} steps to t = {:g} s (strain {:g})",
           AGGFLOW_VERSION_STRING, scene_.threads, system_.state().size(), clock.dt, end_step_, scene_.end_time,
           scene_.end_time * ph.shear_rate);
  std::string inter;
  for (const auto& c : cfg_.interactions) inter += (inter.empty() ? "" : ", ") + c.type;
  log.info("components: aggregate {} | interactions [{}] | flow {} | integrator {} (stable dt < {:g} s: {})",
           cfg_.aggregate.type, inter, cfg_.flow.type, cfg_.integrator.type, stable_dt_, stable_dt_why_);
  const double rp = ph.particle_radius;
  log.info("physics: Rp {:g} m | A_H {:g} J | gamma-dot {:g} 1/s | (Ff/p)max {:g} N{}", rp, ph.hamaker, ph.shear_rate,
           120.0 * std::numbers::pi * ph.fluid_viscosity * ph.shear_rate * rp * rp,
           bonds_json_.contains("fn_max_N") ? fmt::format(" | (Fn)max {:g} N", bonds_json_["fn_max_N"].get<double>())
                                            : std::string());
  for (const auto& n : scene_.notes) log.info("note: {}", n);
  if (scene_.comm->size() > 1)
    log.info("MPI: {} ranks; rank 0 writes the run's files. A lattice flow (lbm, lbm_ibm) splits its lattice over "
             "them; the particles, and any other flow, run whole on every rank (docs/lbm.md)", scene_.comm->size());
}

std::string Simulation::checkpoint_file(int rank) {
  return rank == 0 ? std::string(kCheckpointFile) : fmt::format("checkpoint.rank-{}.h5", rank);
}

bool Simulation::interrupted() const {
  const bool mine = interrupt_flag().load(std::memory_order_relaxed);
  if (scene_.comm->size() == 1) return mine;
  // The signal reaches the ranks at different steps: they agree every 64 steps (one small reduction).
  return system_.clock().step % 64 == 0 && scene_.comm->any(mine);
}

void Simulation::check_buildable() { build(); }

std::string Simulation::identity() const {
  // What a checkpoint must match to be continued: the build and every resolved parameter.
  return nlohmann::json{{"build", kernel_build_id()}, {"version", AGGFLOW_VERSION_STRING}, {"config", cfg_.resolved()}}
      .dump();
}

StateArchive Simulation::snapshot() const {
  StateArchive a;
  auto root = a.root();
  root.put("meta/identity", identity());
  root.put("meta/config_file", cfg_.file);
  root.put("meta/config_text", cfg_.source_text);
  root.put("meta/overrides", nlohmann::json(cfg_.overrides).dump());
  root.put("meta/plugins", nlohmann::json(cfg_.extra_plugins).dump());
  system_.save(root.scope("system"));
  for (std::size_t k = 0; k < observables_.size(); ++k) observables_[k]->save(root.scope(fmt::format("observables/{}", k)));
  // Outputs: their own state and their files as they are now (flushed), so that a resumed run
  // puts them back and continues them without a gap, whatever a kill left in them.
  std::vector<std::string> files;
  for (std::size_t k = 0; k < outputs_.size(); ++k) {
    outputs_[k]->save(root.scope(fmt::format("outputs/{}", k)));
    for (const auto& f : outputs_[k]->files()) files.push_back(f);
  }
  for (const auto& f : flow_->files()) files.push_back(f);
  for (std::size_t k = 0; k < files.size(); ++k) {
    const fs::path p = scene_.out_dir / files[k];
    std::ifstream in(p, std::ios::binary);
    if (!in) continue;  // not written (yet)
    std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    root.put(fmt::format("files/{}/name", k), files[k]);
    root.put_bytes(fmt::format("files/{}/bytes", k), std::move(bytes));
  }
  root.put_int("loop/timeseries_bytes", timeseries_ ? static_cast<std::int64_t>(timeseries_->size()) : 0);
  root.put("loop/wall_s", wall_time());
  return a;
}

void Simulation::write_checkpoint() {
  for (auto& o : outputs_) o->flush();
  const StateArchive a = snapshot();
  a.write_file(scene_.out_dir / checkpoint_file(scene_.comm->rank()));
  ++checkpoints_written_;
}

void Simulation::setup_resume(const StateArchive& ckpt) {
  if (set_up_) throw Error("setup_resume on a simulation that is already set up");
  const auto root = ckpt.root();
  build();
  if (root.text("meta/identity") != identity()) {
    const auto saved = nlohmann::json::parse(root.text("meta/identity"), nullptr, false);
    const auto now = nlohmann::json::parse(identity());
    std::string why = "its resolved configuration differs from this one";
    if (saved.is_discarded()) why = "its identity is unreadable";
    else if (saved.value("build", "") != now.value("build", ""))
      why = fmt::format("it was written by another build ({}; this is {})", saved.value("build", "?"), now.value("build", "?"));
    else if (saved.value("version", "") != now.value("version", ""))
      why = fmt::format("it was written by aggflow {} (this is {})", saved.value("version", "?"), now.value("version", "?"));
    throw CheckpointError(fmt::format("the checkpoint in {} does not belong to this run: {}", scene_.out_dir.string(), why));
  }
  // Restore every component; nothing is written until all of it has been read.
  system_.restore(root.scope("system"));
  for (std::size_t k = 0; k < observables_.size(); ++k) observables_[k]->restore(root.scope(fmt::format("observables/{}", k)));
  for (std::size_t k = 0; k < outputs_.size(); ++k) outputs_[k]->restore(root.scope(fmt::format("outputs/{}", k)));
  const auto ts_bytes = root.integer("loop/timeseries_bytes");
  prior_wall_s_ = root.real("loop/wall_s");
  if (replica()) {  // rank 0 puts the files back
    open_outputs(true);
    resumed_at_step_ = system_.clock().step;
    set_up_ = true;
    return;
  }
  std::vector<std::pair<fs::path, const std::vector<std::uint8_t>*>> files;
  for (std::size_t k = 0; root.has(fmt::format("files/{}/name", k)); ++k)
    files.emplace_back(scene_.out_dir / root.text(fmt::format("files/{}/name", k)), &root.bytes(fmt::format("files/{}/bytes", k)));
  const fs::path ts = scene_.out_dir / "timeseries.csv";
  std::error_code ec;
  if (!fs::exists(ts) || static_cast<std::int64_t>(fs::file_size(ts, ec)) < ts_bytes)
    throw CheckpointError(fmt::format("{} is shorter than at the checkpoint: the run directory was changed", ts.string()));

  // Put the outputs back as they were at the checkpoint, then continue them.
  fs::resize_file(ts, static_cast<std::uintmax_t>(ts_bytes), ec);
  if (ec) throw IoError(fmt::format("cannot truncate {}: {}", ts.string(), ec.message()));
  for (const auto& [path, bytes] : files) {
    write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()));
  }
  open_outputs(true);
  resumed_at_step_ = system_.clock().step;
  set_up_ = true;
  scene_.log->info("aggflow {} | resumed at step {} of {} (t = {:g} s, strain {:.4g}) from {}", AGGFLOW_VERSION_STRING,
                   system_.clock().step, end_step_, system_.clock().time, system_.clock().strain(),
                   (scene_.out_dir / kCheckpointFile).string());
}

void Simulation::compute_forces() { system_.evaluate(system_.state(), system_.forces(), system_.clock()); }

void Simulation::step() {
  system_.begin_step();
  integrator_->advance(system_);
}

void Simulation::check_state() const {
  const ParticleState& state = system_.state();
  const Clock& clock = system_.clock();
  const ForceAccumulator& acc = const_cast<System&>(system_).forces();
  // One finiteness test of a sum (x - x is 0 for finite x, NaN for NaN or Inf); the detailed loop
  // runs only when it fails (studies/benchmarks/dem.md).
  double z = 0.0;
  for (std::size_t i = 0; i < state.size(); ++i)
    z += (state.x[i] - state.x[i]).sum() + (state.v[i] - state.v[i]).sum() + (state.omega[i] - state.omega[i]).sum();
  for (std::size_t i = 0; z != 0.0 && i < state.size(); ++i) {
    if (!state.x[i].allFinite() || !state.v[i].allFinite() || !state.omega[i].allFinite()) {
      const Eigen::Vector3d f = i < acc.size() ? acc.gamma[i] : Eigen::Vector3d::Zero();
      throw NumericalError(fmt::format(
          "step {} (t = {:g} s): particle {} has a non-finite state (x = [{:g}, {:g}, {:g}] m, v = [{:g}, {:g}, {:g}] "
          "m/s); force on it at this step: [{:g}, {:g}, {:g}] N; the step is probably above the stability bound "
          "({:g} s: {})",
          clock.step, clock.time, i, state.x[i].x(), state.x[i].y(), state.x[i].z(), state.v[i].x(), state.v[i].y(),
          state.v[i].z(), f.x(), f.y(), f.z(), stable_dt_, stable_dt_why_));
    }
  }
  // Overlap of the solid spheres: beyond the Born wall, where no cohesive model is valid.
  if (interactions_.empty() || !bonds_json_.contains("fn_max_N")) return;
  for (const auto& p : system_.neighbors().pairs()) {
    const double c = state.radius[p.i] + state.radius[p.j];
    if ((state.x[p.j] - state.x[p.i]).squaredNorm() <= c * c) {
      const double r = (state.x[p.j] - state.x[p.i]).norm();
      const Eigen::Vector3d f = p.j < acc.size() ? acc.gamma[p.j] : Eigen::Vector3d::Zero();
      throw NumericalError(fmt::format(
          "step {} (t = {:g} s): particles {} and {} overlap (surface gap {:g} m < 0), beyond the Born wall where the "
          "interaction models are not valid; force on {}: [{:g}, {:g}, {:g}] N; lower run.dt_s (stability bound "
          "{:g} s: {})",
          clock.step, clock.time, p.i, p.j, r - state.radius[p.i] - state.radius[p.j], p.j, f.x(), f.y(), f.z(),
          stable_dt_, stable_dt_why_));
    }
  }
}

void Simulation::write_timeseries_row() {
  if (!timeseries_) return;  // a replica rank
  std::vector<double> row;
  for (auto* o : samplers_) o->values(row);
  const Clock& clock = system_.clock();
  std::string line = fmt::format("{:.10g},{:.10g}", clock.time, clock.strain());
  // An undefined value (Df of fewer than two particles) is an empty field, as null is in results.csv.
  for (double v : row) line += ',' + (std::isfinite(v) ? fmt::format("{:.10g}", v) : std::string());
  timeseries_->append(line + '\n');  // reaches the file, or IoError naming it (a full disk: exit 4)
}

nlohmann::json Simulation::make_summary(const std::string& status, const std::string& message, double wall_s) {
  const Clock& clock = system_.clock();
  const NeighborList& neighbors = system_.neighbors();
  nlohmann::json j;
  j["aggflow_version"] = AGGFLOW_VERSION_STRING;
  j["status"] = status;
  if (!message.empty()) j["message"] = message;
  j["n_particles"] = system_.state().size();
  for (auto& o : observables_) o->summary(j);
  j["steps"] = clock.step;
  j["simulated_time_s"] = clock.time;
  j["strain"] = clock.strain();
  j["wall_time_s"] = wall_s;
  j["setup_wall_time_s"] = setup_wall_s_;
  // The process's peak resident memory (a sweep runs each case in a process of its own).
  if (rusage ru{}; getrusage(RUSAGE_SELF, &ru) == 0) j["peak_memory_MiB"] = static_cast<double>(ru.ru_maxrss) / 1024.0;
  const long long stepped = clock.step - std::max(0LL, resumed_at_step_);
  j["time_per_step_s"] = stepped > 0 ? (wall_s - prior_wall_s_ - setup_wall_s_) / static_cast<double>(stepped) : 0.0;
  j["threads"] = scene_.threads;
  j["ranks"] = scene_.comm->size();  // MPI ranks of the run (1 without MPI), a top-level key of the contract
  j["dt_s"] = clock.dt;
  j["stability"] = {{"max_stable_dt_s", stable_dt_}, {"bound", stable_dt_why_}};
  for (const auto& [name, report] : block_reports_.items()) j[name] = report;
  j["neighbors"] = {{"pairs", neighbors.pairs().size()}, {"rebuilds", neighbors.rebuilds()},
                    {"cutoff_gap_m", neighbors.cutoff_gap()}, {"skin_m", neighbors.skin()}};
  j["checkpoint"] = {{"written", checkpoints_written_},
                     {"interval_steps", checkpoint_every_},
                     {"resumed_at_step", resumed_at_step_ >= 0 ? nlohmann::json(resumed_at_step_) : nlohmann::json(nullptr)}};
  j["notes"] = scene_.notes;
  for (auto& m : interactions_) m->summary(j);
  if (flow_) flow_->summary(j);
  if (integrator_) integrator_->summary(j);
  if (generator_) generator_->summary(j);
  for (auto& o : outputs_) o->summary(j);
  j["config"] = cfg_.resolved();
  return j;
}

double Simulation::wall_time() const {
  if (!running_) return prior_wall_s_;
  return prior_wall_s_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - run_t0_).count();
}

RunResult Simulation::run() {
  run_t0_ = std::chrono::steady_clock::now();
  running_ = true;
  RunResult res;
  std::exception_ptr err;
  auto wall = [&] { return wall_time(); };
  const bool resumed = resumed_at_step_ >= 0;
  try {
    setup();
    const Clock& clock = system_.clock();
    const long long check_every = cfg_.run.integer("check_interval");
    const double progress_s = cfg_.run.real("progress_interval_s");
    double next_progress = progress_s;
    auto sample = [&] {
      for (auto* o : samplers_) o->sample(system_.state(), clock);
      write_timeseries_row();
    };
    auto write_outputs = [&](bool final_frame) {
      PairView pv{system_.neighbors().pairs(), system_.history()};
      for (auto& o : outputs_)
        if ((o->hooks() & kHookWrite) && (final_frame || clock.step % o->interval() == 0))
          o->write(system_.state(), clock, pv);
    };
    if (!resumed) {
      check_state();
      sample();
      write_outputs(false);
    }
    res.status = "completed";
    while (clock.step < end_step_) {
      step();
      if (clock.step % check_every == 0) check_state();
      bool stop = false;
      std::string stop_reason;
      if (clock.step % sample_every_ == 0 || clock.step == end_step_) {
        sample();
        for (auto* o : samplers_)
          if (!stop && o->stop_requested()) stop = true, stop_reason = o->stop_reason();
        for (auto* o : samplers_)
          if (std::string why = o->goal_reached(); !why.empty() && res.message.empty()) res.message = why;
      }
      write_outputs(false);
      if (progress_s > 0 && (clock.step & 1023) == 0 && wall() > next_progress) {
        const double rate = static_cast<double>(clock.step - std::max(0LL, resumed_at_step_)) /
                            std::max(1e-9, wall() - prior_wall_s_ - setup_wall_s_);
        scene_.log->info("step {}/{} ({:.1f} %) | strain {:.4g} | {:.3g} steps/s | ETA {:.0f} s", clock.step, end_step_,
                         100.0 * double(clock.step) / double(end_step_), clock.strain(), rate,
                         double(end_step_ - clock.step) / rate);
        next_progress = wall() + progress_s;
      }
      if (!res.message.empty()) break;  // completed: an observable reached the goal of the run
      if (stop) {
        res.status = "stopped";
        res.message = stop_reason.empty() ? "an observable asked to stop" : stop_reason;
        break;
      }
      if (interrupted()) {
        res.status = "interrupted";
        res.message = fmt::format("interrupted at step {}; continue with `aggflow resume {}`", clock.step,
                                  scene_.out_dir.string());
        // An integrator that restarts at a checkpoint would make the resumed run another run: the
        // last scheduled checkpoint stands (a resume rolls back to it), unless there is none yet.
        const bool scheduled = checkpoints_written_ > 0 || resumed_at_step_ >= 0;
        if (!integrator_->checkpoint_changes_run() || !scheduled) {
          if (integrator_->checkpoint_changes_run())
            scene_.log->warn("interrupted before the first scheduled checkpoint: the checkpoint written now restarts "
                             "the integrator, so the resumed run is not bitwise the uninterrupted one");
          write_checkpoint();  // before the closing row and frame below, which a resume rolls back
        } else {
          res.message = fmt::format("interrupted at step {}; `aggflow resume {}` continues from the last scheduled "
                                    "checkpoint (the integrator restarts at checkpoints: one written now would change "
                                    "the run)",
                                    clock.step, scene_.out_dir.string());
        }
        break;
      }
      if (checkpoint_every_ > 0 && clock.step % checkpoint_every_ == 0 && clock.step < end_step_) write_checkpoint();
    }
    if (clock.step % sample_every_ != 0 && clock.step != end_step_) sample();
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
  res.summary = make_summary(res.status, res.message, wall());
  if (!replica() && (set_up_ || fs::exists(scene_.out_dir))) {
    // Written to a temporary name and renamed: a summary.json that exists is always complete
    // (sweeps rely on it to know that a case finished). One that cannot be written is an I/O failure.
    try {
      write_file_atomic(scene_.out_dir / "summary.json",
                        res.summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + '\n');
    } catch (const IoError& e) {
      scene_.log->error("{}", e.what());
      if (!err) err = std::current_exception();
    }
  }
  // A finished run needs no checkpoint; an interrupted or failed one keeps its last.
  if (res.status == "completed" || res.status == "stopped") {
    std::error_code ec;
    fs::remove(scene_.out_dir / checkpoint_file(scene_.comm->rank()), ec);
  }
  if (err) std::rethrow_exception(err);
  return res;
}

}  // namespace aggflow
