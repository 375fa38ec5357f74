// The study block (docs/study.md): a run specified by the study's own parameters, ((Ff/p)max, F*n,
// F*t) and a reference aggregate, resolved into physical constants before the components are built:
//   gamma-dot = (Ff/p)max / (120 pi mu Rp^2)             (docs/study.md)
//   A_H       = F*n (Ff/p)max / ((Fn)max per unit A_H)   (every cohesive law is linear in A_H)
//   k_t       = F*t (Ff/p)max / d_max                    ((Ft)max = k_t d_max)
// The tangential model is the interaction that declares a parameter with the role of k_t (and that
// of d_max as a fraction of the diameter; a string parameter with the form's role says whether a
// bond is the study's two springs): modules/capabilities/param_roles.hpp.
#include "modules/study/study_block.hpp"

#include "modules/capabilities/param_roles.hpp"

#include "aggflow/config.hpp"
#include "aggflow/error.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <numbers>

namespace aggflow::modules {

namespace {

struct TangentialModel {
  std::size_t index = 0;              ///< in cfg.interactions
  std::string stiffness, elongation;  ///< names of its k_t and d_max_rel parameters
  std::string form;                   ///< name of its form parameter ("" when it has none)
  explicit operator bool() const { return !stiffness.empty(); }
};

TangentialModel tangential_model(const RunConfig& cfg, const Registries& reg) {
  for (std::size_t k = 0; k < cfg.interactions.size(); ++k) {
    const auto* info = reg.interactions.find(cfg.interactions[k].type);
    if (!info) continue;
    const auto* ks = info->params.with_role(roles::kTangentialStiffness);
    const auto* ds = info->params.with_role(roles::kCriticalElongationRel);
    const auto* fs = info->params.with_role(roles::kTangentialForm);
    if (ks && ds) return {k, ks->name, ds->name, fs ? fs->name : std::string()};
  }
  return {};
}

void declare(ParamDecl& d) {
  d.integer_optional("aggregate", "reference aggregate of the study, 1..10 (sets the generator's `reference`)").min(1).max(10);
  d.real_optional("ffp_max_N", "N", "shear-induced force scale (Ff/p)max = 120 pi mu gamma-dot Rp^2; sets gamma-dot")
      .positive();
  d.real_optional("fn_ratio", "1", "F*n = (Fn)max/(Ff/p)max; sets the Hamaker constant").positive();
  d.real_optional("ft_ratio", "1", "F*t = (Ft)max/(Ff/p)max; sets the tangential stiffness k_t").positive();
}

void check(const RunConfig&, ConfigChecker& c) {
  const int n_ratio = c.given("study.ffp_max_N") + c.given("study.fn_ratio") + c.given("study.ft_ratio");
  if (n_ratio != 0 && n_ratio != 3)
    c.error(c.mark("study"), "study.ffp_max_N, study.fn_ratio and study.ft_ratio go together: give all three or none");
  if (n_ratio == 3)
    for (const char* key : {"fluid.shear_rate_1_s", "particles.hamaker_J"})
      if (c.given(key))
        c.error(c.mark(key), fmt::format("'{}' is set both directly and through the study's force ratios; give one of them",
                                         std::string(key).substr(std::string(key).find('.') + 1)));
}

void resolve(RunConfig& cfg, Scene& scene, const Registries& reg) {
  Physics& ph = scene.physics;
  const double rp = ph.particle_radius;
  const Params& st = cfg.blocks.at("study");
  if (st.has("ffp_max_N")) {
    const double ffp = st.real("ffp_max_N"), fn = st.real("fn_ratio"), ft = st.real("ft_ratio");
    ph.shear_rate = ffp / (120.0 * std::numbers::pi * ph.fluid_viscosity * rp * rp);
    // (Fn)max per unit A_H, from probe copies of the interactions built with A_H = 1.
    Scene unit = scene;
    unit.physics.hamaker = 1.0;
    std::vector<std::shared_ptr<void>> libs;
    std::vector<std::unique_ptr<InteractionModel>> probe;
    unit.interactions.clear();
    for (const auto& c : cfg.interactions) {
      probe.push_back(build_component(reg.interactions, c, unit, libs));
      unit.interactions.push_back(probe.back().get());
    }
    const double fmax_per_hamaker = unit.max_attraction(rp, rp);
    if (!(fmax_per_hamaker > 0.0))
      throw ConfigError(st.item("fn_ratio")->mark.str(),
                        "study.fn_ratio needs a cohesive interaction with a force barrier; the configured "
                        "interactions have no attraction");
    ph.hamaker = fn * ffp / fmax_per_hamaker;
    cfg.particles.set("hamaker_J", ph.hamaker, ValueOrigin::Derived);
    cfg.fluid.set("shear_rate_1_s", ph.shear_rate, ValueOrigin::Derived);
    if (const auto tm = tangential_model(cfg, reg)) {
      Params& p = cfg.interactions[tm.index].params;
      if (p.given(tm.stiffness))
        throw ConfigError(p.item(tm.stiffness)->mark.str(),
                          fmt::format("{} is set both directly and through study.ft_ratio; give one of them", tm.stiffness));
      const double dmax = p.real(tm.elongation) * 2.0 * rp;
      p.set(tm.stiffness, ft * ffp / dmax, ValueOrigin::Derived);
    } else {
      scene.notes.push_back("study.ft_ratio has no effect: no interaction declares a tangential stiffness");
    }
  }
  if (st.has("aggregate")) {
    Params& ap = cfg.aggregate.params;
    if (ap.has("reference")) {
      if (ap.given("reference") && ap.integer("reference") != st.integer("aggregate"))
        throw ConfigError(ap.item("reference")->mark.str(), "aggregate.reference and study.aggregate disagree; give one of them");
      ap.set("reference", st.integer("aggregate"), ValueOrigin::Derived);
    } else {
      std::string note = fmt::format("study.aggregate = {} is ignored: aggregate.type '{}' does not take a reference",
                                     st.integer("aggregate"), cfg.aggregate.type);
      if (scene.log) scene.log->info("{}", note);
      scene.notes.push_back(note);
    }
  }
}

nlohmann::json report(const RunConfig& cfg, const Scene& scene, const Registries& reg, const nlohmann::json& bonds) {
  const Physics& ph = scene.physics;
  const double rp = ph.particle_radius;
  nlohmann::json j = nlohmann::json::object();
  for (const char* k : {"equilibrium_gap_m", "fn_max_N"})
    if (bonds.contains(k)) j[k] = bonds[k];
  j["hamaker_J"] = ph.hamaker;
  j["shear_rate_1_s"] = ph.shear_rate;
  const double ffp = 120.0 * std::numbers::pi * ph.fluid_viscosity * ph.shear_rate * rp * rp;
  j["ffp_max_N"] = ffp;
  if (const auto tm = tangential_model(cfg, reg)) {
    const Params& p = cfg.interactions[tm.index].params;
    const double dmax = p.real(tm.elongation) * 2.0 * rp;
    j["k_t_N_m"] = p.real(tm.stiffness);
    j["d_max_m"] = dmax;
    j["ft_max_N"] = p.real(tm.stiffness) * dmax;
    // (Ft)max = k_t d_max is one spring's force at its cap (the force ratio F*t); a bond of the study's
    // two springs (eqs. 11-13) slides against both: 2 k_t d_max (docs/interactions.md §4.6).
    const bool two_springs = !tm.form.empty() && p.str(tm.form) == "two_spring";
    j["ft_max_nominal_N"] = p.real(tm.stiffness) * dmax;
    j["ft_pair_sliding_cap_N"] = (two_springs ? 2.0 : 1.0) * p.real(tm.stiffness) * dmax;
    if (ffp > 0) j["ft_ratio"] = p.real(tm.stiffness) * dmax / ffp;
  }
  if (j.contains("fn_max_N") && ffp > 0) j["fn_ratio"] = j["fn_max_N"].get<double>() / ffp;
  if (const Params& st = cfg.blocks.at("study"); st.has("aggregate")) j["aggregate"] = st.integer("aggregate");
  return j;
}

}  // namespace

void register_study(Registries& r) {
  ConfigResolver block;
  block.name = "study";
  block.doc = "study parameters";
  declare(block.params);
  block.check = check;
  block.resolve = resolve;
  block.report = report;
  r.resolvers.push_back(std::move(block));
}

}  // namespace aggflow::modules
