// H5MD 1.1 particle output (de Buyl, Colberg, Höfling 2014; http://h5md.nongnu.org/).
// Layout: docs/aggregates.md "H5MD layout".
#include "modules/output/h5md.hpp"

#include "aggflow/build_info.hpp"
#include "aggflow/error.hpp"
#include "modules/observables/morphology.hpp"
#include "modules/observables/morphology_observable.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

namespace aggflow::outputs {

namespace {
// Lengths in nanometres: the H5MD units module allows any SI-prefixed unit, and MDAnalysis'
// H5MD reader knows nm (and Angstrom, pm, fm) but not m. Everything else is in SI base units.
constexpr double kNmPerM = 1e9;
}  // namespace

void H5md::declare(ParamDecl& d) {
  d.string("file", "trajectory.h5", "file name, relative to the run's output directory");
  d.real("interval_strain", 0.1, "1",
         "strain between frames (interval in steps = round(interval_strain / (shear_rate dt)), at least 1; "
         "without shear, where strain does not advance: 100 frames over the run, as the samples)")
      .positive();
  d.real("bond_gap_m", observables::Morphology::kDefaultBondGap, "m",
         "surface gap below which a pair is written as a bond (/connectivity/aggregate/bonds)")
      .positive();
  d.string("author", "", "H5MD /h5md/author name (empty: $USER, else 'unknown')");
}

H5md::H5md(const Params& p, const Scene& s)
    : file_(p.str("file")), author_(p.str("author")), interval_strain_(p.real("interval_strain")), bond_gap_(p.real("bond_gap_m")) {
  interval_ = s.strain_interval_steps(interval_strain_);
}

H5md::~H5md() {
  try {
    finish();
  } catch (...) {
  }
}

H5md::Series H5md::make_series(const h5::Group& g, const std::vector<std::uint64_t>& shape, bool integer) {
  Series s;
  s.step = g.create_series("step", {}, true);
  s.time = g.create_series("time", {}, false);
  s.value = g.create_series("value", shape, integer, shape.empty() ? 256 : (shape[0] > 1000 ? 4 : 64));
  return s;
}

void H5md::Series::append(long long st, double t, const double* v, std::size_t n) {
  const std::int64_t s64 = st;
  step.append(&s64, 1);
  time.append(&t, 1);
  value.append(v, n);
}
void H5md::Series::append(long long st, double t, const std::int64_t* v, std::size_t n) {
  const std::int64_t s64 = st;
  step.append(&s64, 1);
  time.append(&t, 1);
  value.append(v, n);
}

H5md::Series H5md::open_series(const h5::Group& g) {
  Series s;
  s.step = g.open_dataset("step");
  s.time = g.open_dataset("time");
  s.value = g.open_dataset("value");
  return s;
}

void H5md::reopen() {
  h5_ = std::make_unique<h5::File>(filename_, h5::File::Mode::ReadWrite);
  const auto agg = h5_->open_group("particles/aggregate");
  pos_ = open_series(agg.open_group("position"));
  vel_ = open_series(agg.open_group("velocity"));
  omega_ = open_series(agg.open_group("angular_velocity"));
  bonds_ = open_series(h5_->open_group("connectivity/aggregate/bonds"));
  const auto obs = h5_->open_group("observables");
  df_ = open_series(obs.open_group("df"));
  rg_ = open_series(obs.open_group("rg"));
  clusters_ = open_series(obs.open_group("n_clusters"));
  nbonds_ = open_series(obs.open_group("n_bonds"));
  if (pos_.step.shape().at(0) != static_cast<std::uint64_t>(frames_))
    throw CheckpointError(fmt::format("h5md: {} holds {} frames, the checkpoint {}", filename_, pos_.step.shape().at(0),
                                      frames_));
}

void H5md::save(const StateArchive::Scope& a) const {
  a.put("frames", std::vector<std::int64_t>{frames_, last_step_});
}

void H5md::restore(const StateArchive::Scope& a) {
  const auto& v = a.ints("frames", 2);
  frames_ = v[0];
  last_step_ = v[1];
}

void H5md::open(const Scene& s, const ParticleState& st, const nlohmann::json& resolved_config, bool resume) {
  // the kernel's rule for strain intervals (without shear: 100 frames over the run, as the samples)
  interval_ = s.strain_interval_steps(interval_strain_);
  std::filesystem::path p(file_);
  if (p.is_relative() && !s.out_dir.empty()) p = s.out_dir / p;
  filename_ = p.string();
  n_ = st.size();
  max_bonds_ = std::max<std::size_t>(1, 6 * n_);  // kissing number 12: at most 6N bonds among equal spheres
  rp_ = st.radius.empty() ? s.physics.particle_radius : st.radius[0];
  if (resume) return reopen();
  h5_ = std::make_unique<h5::File>(filename_, h5::File::Mode::Create);
  auto& f = *h5_;

  auto h5md = f.group("h5md");
  h5md.attr("version", std::vector<std::int64_t>{1, 1});
  std::string author = author_;
  if (author.empty()) {
    const char* u = std::getenv("USER");
    author = u && *u ? u : "unknown";
  }
  // String types as H5MD 1.1 and its units module prescribe them (hdf5.hpp, Str).
  h5md.group("author").attr("name", author, h5::Str::Fixed);
  auto creator = h5md.group("creator");
  creator.attr("name", std::string("aggflow"), h5::Str::Fixed);
  creator.attr("version", std::string(AGGFLOW_VERSION_STRING), h5::Str::Fixed);

  auto agg = f.group("particles/aggregate");
  auto box = agg.group("box");
  box.attr("dimension", std::int64_t{3});
  box.attr("boundary", std::vector<std::string>{"none", "none", "none"}, h5::Str::Fixed);
  // Fixed (time-independent) data: a plain dataset (H5MD 1.1 §"time-independent data").
  std::vector<double> radius_nm(st.radius);
  for (auto& r : radius_nm) r *= kNmPerM;
  agg.write("radius", {n_}, radius_nm).attr("unit", std::string("nm"), h5::Str::Ascii);
  agg.write("mass", {n_}, st.mass).attr("unit", std::string("kg"), h5::Str::Ascii);
  const std::vector<std::uint64_t> vec_shape{n_, 3};
  pos_ = make_series(agg.group("position"), vec_shape, false);
  vel_ = make_series(agg.group("velocity"), vec_shape, false);
  omega_ = make_series(agg.group("angular_velocity"), vec_shape, false);
  // H5MD units module: `unit` on each value and time dataset (lengths in nm, the rest SI).
  auto units = h5md.group("modules/units");
  units.attr("version", std::vector<std::int64_t>{1, 0});
  units.attr("system", std::string("SI"), h5::Str::Ascii);
  pos_.value.attr("unit", std::string("nm"), h5::Str::Ascii);
  vel_.value.attr("unit", std::string("m s-1"), h5::Str::Ascii);
  omega_.value.attr("unit", std::string("s-1"), h5::Str::Ascii);

  // Bonds per frame: H5MD connectivity, pairs of particle indices padded with -1 to [6N, 2].
  auto con = f.group("connectivity/aggregate");
  auto bonds = con.group("bonds");
  bonds_ = make_series(bonds, {max_bonds_, 2}, true);
  bonds.attr_reference("particles_group", agg);  // H5MD 1.1: an object reference
  bonds.attr("bond_gap_m", bond_gap_);
  bonds.attr("fill_value", std::int64_t{-1});

  auto obs = f.group("observables");
  df_ = make_series(obs.group("df"), {}, false);
  rg_ = make_series(obs.group("rg"), {}, false);
  rg_.value.attr("unit", std::string("nm"), h5::Str::Ascii);
  clusters_ = make_series(obs.group("n_clusters"), {}, true);
  nbonds_ = make_series(obs.group("n_bonds"), {}, true);
  for (Series* ser : {&pos_, &vel_, &omega_, &bonds_, &df_, &rg_, &clusters_, &nbonds_})
    ser->time.attr("unit", std::string("s"), h5::Str::Ascii);

  auto par = f.group("parameters");
  par.attr("config", resolved_config.dump());
  par.attr("interval_steps", static_cast<std::int64_t>(interval_));
  par.attr("interval_strain", interval_strain_);
  f.flush();
  if (s.log) {
    if (s.physics.shear_rate > 0.0)
      s.log->info("h5md: writing {} every {} steps (strain {})", filename_, interval_, interval_strain_);
    else
      s.log->info("h5md: writing {} every {} steps (no shear: 100 frames over the run)", filename_, interval_);
  }
}

void H5md::write(const ParticleState& s, const Clock& c, const PairView& /*pairs*/) {
  if (!h5_) throw Error("h5md: write() before open()");
  if (c.step == last_step_) return;  // the loop may call again at the end on an output step
  if (s.size() != n_) throw Error(fmt::format("h5md: particle count changed from {} to {}", n_, s.size()));
  std::vector<double> buf(3 * n_);
  auto put = [&](const std::vector<Eigen::Vector3d>& v, Series& ser, double scale) {
    for (std::size_t i = 0; i < n_; ++i)
      for (int k = 0; k < 3; ++k) buf[3 * i + static_cast<std::size_t>(k)] = scale * v[i][k];
    ser.append(c.step, c.time, buf.data(), buf.size());
  };
  put(s.x, pos_, kNmPerM);
  put(s.v, vel_, 1.0);
  put(s.omega, omega_, 1.0);
  // Bonds from the positions (not from the neighbour list, whose cut-off may be shorter).
  const auto b = morphology::bonds(s.x, s.radius, bond_gap_);
  std::vector<std::int64_t> pairs(2 * max_bonds_, -1);
  for (std::size_t k = 0; k < b.size() && k < max_bonds_; ++k) {
    pairs[2 * k] = b[k].first;
    pairs[2 * k + 1] = b[k].second;
  }
  bonds_.append(c.step, c.time, pairs.data(), pairs.size());
  int nc = 0;
  morphology::clusters(n_, b, &nc);
  const double rg = morphology::radius_of_gyration(s.x);
  const double df = morphology::solve_fractal_dimension(static_cast<double>(n_), rg / rp_).value_or_nan();
  df_.append(c.step, c.time, &df, 1);
  const double rg_nm = kNmPerM * rg;
  rg_.append(c.step, c.time, &rg_nm, 1);
  const std::int64_t nc64 = nc, nb64 = static_cast<std::int64_t>(b.size());
  clusters_.append(c.step, c.time, &nc64, 1);
  nbonds_.append(c.step, c.time, &nb64, 1);
  h5_->flush();  // a crash keeps every frame written so far
  last_step_ = c.step;
  ++frames_;
}

void H5md::flush() {
  if (h5_) h5_->flush();
}

void H5md::finish() {
  if (!h5_) return;
  h5_->flush();
  for (Series* ser : {&pos_, &vel_, &omega_, &bonds_, &df_, &rg_, &clusters_, &nbonds_}) *ser = Series{};
  h5_.reset();
}

void H5md::summary(nlohmann::json& j) const {
  j["h5md"] = {{"file", filename_}, {"frames", frames_}, {"interval_steps", interval_}};
}

}  // namespace aggflow::outputs
