// `aggflow sweep SWEEP.yaml [--out DIR] [--jobs N]` (format and semantics: docs/studies.md).
//
// A sweep file names a base run config and axes; the grid is the product of the axes (zip groups
// vary together, explicit `cases:` are appended). Each case is one `aggflow run` subprocess into
// DIR/cases/<id>/. results.csv (finished cases, grid order) and failures.csv are rewritten
// atomically after every case. Under mpirun (OMPI_COMM_WORLD_SIZE set) the cases are spread over
// the ranks and rank 0 writes the files; otherwise MPI is never initialised.

#include "aggflow/error.hpp"
#include "aggflow/params.hpp"
#include "aggflow/run_lock.hpp"
#include "aggflow/simulation.hpp"
#include "tools/aggflow/cases.hpp"
#include "tools/aggflow/commands.hpp"

#ifdef AGGFLOW_HAVE_MPI
// The C API only (the deprecated C++ bindings would need libmpi_cxx).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

namespace aggflow {

namespace {

using batch::Case;
using batch::Record;
using nlohmann::json;
namespace fs = std::filesystem;

// Short names of the study's axes in case ids; other keys use their last path component.
std::string short_key(const std::string& key) {
  static const std::map<std::string, std::string> k{{"study.aggregate", "a"},   {"study.ffp_max_N", "ffp"},
                                                    {"study.fn_ratio", "fn"},   {"study.ft_ratio", "ft"},
                                                    {"study.fn_max_N", "Fn"},   {"study.ft_max_N", "Ft"}};
  if (auto it = k.find(key); it != k.end()) return it->second;
  auto p = key.find_last_of('.');
  return p == std::string::npos ? key : key.substr(p + 1);
}

std::string fmt6(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

struct Axis {
  std::vector<std::string> keys;                // one key, or the keys of a zip group
  std::vector<std::vector<YAML::Node>> values;  // values[k][i]: key k, point i
  std::size_t size() const { return values.empty() ? 0 : values[0].size(); }
};

// A number as the config reads one (params.hpp: parse_number: finite, no trailing text).
std::optional<double> number(const std::string& text) {
  double v = 0.0;
  std::string why;
  if (!parse_number(text, v, why)) return std::nullopt;
  return v;
}

// The text of `key` for a case: its own overrides, then the common ones, then the base config (the
// empty string when none gives it as a scalar).
std::string lookup_text(const std::string& key, const std::vector<std::string>& sets, const YAML::Node& base) {
  for (auto it = sets.rbegin(); it != sets.rend(); ++it)
    if (it->rfind(key + "=", 0) == 0) return it->substr(key.size() + 1);
  YAML::Node n = YAML::Clone(base);
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) {
    if (!n.IsMap() || !n[part]) return "";
    n = n[part];
  }
  return n.IsScalar() ? n.Scalar() : "";
}

// The value of `key` for a case as a number (lookup_text).
std::optional<double> lookup_real(const std::string& key, const std::vector<std::string>& sets, const YAML::Node& base) {
  const std::string text = lookup_text(key, sets, base);
  if (text.empty()) return std::nullopt;
  return number(text);
}

// `merge_equal_ratios: true`: the inertia-free limit (overdamped without inertia) depends on the
// force ratios, not on the shear rate ((Ff/p)max): in strain the equations are the same
// (docs/studies.md, "Cases that share their force ratios"). Cases whose overrides differ only in
// study.ffp_max_N run once, the first in grid order; the others are reported from it.
void merge_equal_ratios(const fs::path& file, const YAML::Node& key, std::vector<Case>& cases, const YAML::Node& base) {
  std::map<std::vector<std::string>, int> first;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    Case& c = cases[i];
    const std::string integ = lookup_text("integrator.type", c.sets, base);
    const std::string inertia = lookup_text("integrator.inertia", c.sets, base);
    if (integ != "overdamped" || (inertia != "" && inertia != "false"))
      throw ConfigError(batch::where(file, key),
                        "merge_equal_ratios needs the inertia-free integrator (integrator.type: overdamped without "
                        "inertia), where a case depends on its force ratios only; case '" + c.id + "' has integrator '" +
                            integ + "'" + (inertia == "true" ? " with inertia" : "") + "; remove merge_equal_ratios");
    const auto ffp = lookup_real("study.ffp_max_N", c.sets, base);
    if (!ffp || *ffp <= 0)
      throw ConfigError(batch::where(file, key), "merge_equal_ratios needs study.ffp_max_N (axis, set: or base config); case '" +
                                              c.id + "' has none");
    c.ffp_max_N = *ffp;
    std::vector<std::string> k;
    for (const auto& set : c.sets)
      if (set.rfind("study.ffp_max_N=", 0) != 0) k.push_back(set);
    std::sort(k.begin(), k.end());
    if (auto [it, fresh] = first.emplace(k, static_cast<int>(i)); !fresh) c.ran_as = it->second;
  }
}

}  // namespace

namespace batch {

StudyFile load_sweep(const fs::path& file) {
  StudyFile sw;
  std::vector<Override> common;
  const YAML::Node root = open_study_file(file, "sweep", {"description", "base", "set", "axes", "zip", "cases", "jobs", "merge_equal_ratios"},
                                          "a mapping with `base:` and `axes:`", sw, common);
  const YAML::Node base = load_yaml_file(sw.base.string());

  std::vector<Axis> axes;
  if (const auto& ax = root["axes"]) {
    if (!ax.IsMap()) throw ConfigError(where(file, ax), "`axes:` is a mapping key.path: [values]");
    for (const auto& kv : ax) {
      if (!kv.second.IsSequence() || kv.second.size() == 0)
        throw ConfigError(where(file, kv.second), "axis '" + kv.first.Scalar() + "' needs a non-empty list of values");
      Axis a;
      a.keys = {kv.first.Scalar()};
      a.values.emplace_back(kv.second.begin(), kv.second.end());
      axes.push_back(std::move(a));
    }
  }
  if (const auto& zp = root["zip"]) {
    if (!zp.IsSequence()) throw ConfigError(where(file, zp), "`zip:` is a list of groups {key.path: [values], ...} of equal length");
    for (const auto& g : zp) {
      if (!g.IsMap() || g.size() == 0) throw ConfigError(where(file, g), "a zip group is a mapping key.path: [values]");
      Axis a;
      for (const auto& kv : g) {
        if (!kv.second.IsSequence()) throw ConfigError(where(file, kv.second), "zip key '" + kv.first.Scalar() + "' needs a list");
        if (!a.values.empty() && kv.second.size() != a.size())
          throw ConfigError(where(file, kv.second), "zip key '" + kv.first.Scalar() + "' has " + std::to_string(kv.second.size()) +
                                                        " values, the group's first key " + std::to_string(a.size()));
        a.keys.push_back(kv.first.Scalar());
        a.values.emplace_back(kv.second.begin(), kv.second.end());
      }
      axes.push_back(std::move(a));
    }
  }
  // The grid: product of the axes, the first axis varying slowest.
  if (!axes.empty()) {
    std::vector<std::size_t> idx(axes.size(), 0);
    while (true) {
      Case c;
      for (const auto& o : common) c.add(o);
      std::vector<std::string> id;
      std::optional<std::pair<double, YAML::Node>> fn_N, ft_N;
      for (std::size_t a = 0; a < axes.size(); ++a)
        for (std::size_t k = 0; k < axes[a].keys.size(); ++k) {
          const std::string& key = axes[a].keys[k];
          const YAML::Node& v = axes[a].values[k][idx[a]];
          const std::string text = yaml_text(v);
          c.axes[key] = text;
          std::string val = text;
          if (key == "study.aggregate" && text.size() == 1) val = "0" + text;  // a01..a10 sort as numbers
          id.push_back(short_key(key) + val);
          if (key == "study.fn_max_N" || key == "study.ft_max_N") {
            const auto n = number(text);
            if (!n || *n <= 0) throw ConfigError(where(file, v), key + " must be a force in N (a positive number), got '" + text + "'");
            (key == "study.fn_max_N" ? fn_N : ft_N) = std::pair{*n, v};
          } else {
            c.add({key + "=" + text, mark_of(file.string(), v)});
          }
        }
      // (Fn)max, (Ft)max in N (sweep-only keys): the ratios follow from this case's (Ff/p)max.
      if (fn_N || ft_N) {
        auto ffp = lookup_real("study.ffp_max_N", c.sets, base);
        if (!ffp || *ffp <= 0)
          throw ConfigError(where(file, (fn_N ? fn_N : ft_N)->second),
                            "study.fn_max_N/ft_max_N axes need study.ffp_max_N (axis, set: or base config)");
        if (fn_N) c.add({"study.fn_ratio=" + fmt6(fn_N->first / *ffp), mark_of(file.string(), fn_N->second)});
        if (ft_N) c.add({"study.ft_ratio=" + fmt6(ft_N->first / *ffp), mark_of(file.string(), ft_N->second)});
      }
      std::string s;
      for (const auto& p : id) s += (s.empty() ? "" : "_") + p;
      c.id = sanitize_id(s);
      sw.cases.push_back(std::move(c));
      bool more = false;
      for (std::size_t a = axes.size(); a-- > 0;) {
        if (++idx[a] < axes[a].size()) {
          more = true;
          break;
        }
        idx[a] = 0;
      }
      if (!more) break;
    }
  }
  if (const auto& cs = root["cases"]) {
    if (!cs.IsSequence()) throw ConfigError(where(file, cs), "`cases:` is a list of {id: NAME, set: ...}");
    for (const auto& n : cs) {
      Case c;
      for (const auto& o : common) c.add(o);
      if (!n.IsMap() || !n["id"]) throw ConfigError(where(file, n), "a case needs an `id:`");
      c.id = sanitize_id(n["id"].Scalar());
      for (const auto& o : parse_sets(n["set"], file)) {
        c.add(o);
        const auto eq = o.set.find('=');
        c.axes[o.set.substr(0, eq)] = o.set.substr(eq + 1);
      }
      sw.cases.push_back(std::move(c));
    }
  }
  if (sw.cases.empty()) throw ConfigError(file.string() + ":1:1", "the sweep has no cases: give `axes:`, `zip:` or `cases:`");
  std::map<std::string, int> seen;
  for (auto& c : sw.cases)
    if (int n = seen[c.id]++; n > 0) c.id += "_" + std::to_string(n + 1);
  if (const YAML::Node m = root["merge_equal_ratios"]) {
    bool on = false;
    if (!m.IsScalar() || !YAML::convert<bool>::decode(m, on))
      throw ConfigError(where(file, m), "`merge_equal_ratios:` is true or false, got '" + yaml_text(m) + "'");
    if (on) merge_equal_ratios(file, m, sw.cases, base);
  }
  return sw;
}

}  // namespace batch

namespace {

// The contract's columns; a merge_equal_ratios sweep adds `ran_as`, the case each row was run as.
const char* kResultsHeader = "case,aggregate,ffp_max_N,fn_ratio,ft_ratio,outcome,mean_df,breakage_time_s,df_before_breakage";

std::string study_field(const json& v) { return v.is_number_float() ? fmt6(v.get<double>()) : batch::csv_number(v); }

void write_tables(const fs::path& out, const std::vector<Case>& cases, const std::vector<Record>& recs) {
  const bool merged = std::any_of(cases.begin(), cases.end(), [](const Case& c) { return c.ran_as >= 0; });
  std::string res = std::string(kResultsHeader) + (merged ? ",ran_as\n" : "\n"), fail = "case,status,exit_code,reason\n";
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const int from = cases[i].ran_as;
    const Record& rec = from < 0 ? recs[i] : recs[static_cast<std::size_t>(from)];
    const json& d = rec.data;
    if (rec.state == "done") {
      // A case run as another: its own (Ff/p)max, and the breakage time at its own shear rate
      // (proportional to (Ff/p)max: the same strain).
      json ffp = d["ffp_max_N"], t_break = d["breakage_time_s"];
      std::string ran_as;
      if (from >= 0) {
        const double scale = cases[static_cast<std::size_t>(from)].ffp_max_N / cases[i].ffp_max_N;
        ffp = cases[i].ffp_max_N;
        if (t_break.is_number()) t_break = t_break.get<double>() * scale;
        ran_as = cases[static_cast<std::size_t>(from)].id;
      }
      res += batch::csv_field(cases[i].id) + "," + study_field(d["aggregate"]) + "," + study_field(ffp) + "," +
             study_field(d["fn_ratio"]) + "," + study_field(d["ft_ratio"]) + "," +
             (d.value("broke", false) ? "broke" : "survived") + "," + batch::csv_number(d["df_mean_last_rotation"]) + "," +
             batch::csv_number(t_break) + "," + batch::csv_number(d["df_before_breakage"]) +
             (merged ? "," + batch::csv_field(ran_as) : std::string()) + "\n";
    } else if (rec.state == "failed") {
      fail += batch::csv_field(cases[i].id) + "," + batch::csv_field(d.value("status", "")) + "," +
              batch::csv_number(d.value("exit_code", json(nullptr))) + "," + batch::csv_field(d.value("reason", "")) + "\n";
    }
  }
  batch::write_atomic(out / "results.csv", res);
  batch::write_atomic(out / "failures.csv", fail);
}

json case_json(const batch::StudyFile& sw, const Case& c) {
  json j = {{"id", c.id}, {"sets", c.sets}, {"axes", c.axes}};
  if (c.ran_as >= 0) j["ran_as"] = sw.cases[static_cast<std::size_t>(c.ran_as)].id;
  return j;
}

struct Mpi {
  int rank = 0, size = 1;
  bool on = false;
  Mpi() {
    const bool launched = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK") || std::getenv("PMI_SIZE");
    if (!launched) return;
#ifdef AGGFLOW_HAVE_MPI
    MPI_Init(nullptr, nullptr);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    on = true;
#else
    std::cerr << "aggflow: warning: started under an MPI launcher but built without MPI; every rank would run the "
                 "whole sweep, so this one runs it alone\n";
    const char* r = std::getenv("OMPI_COMM_WORLD_RANK");
    if (r && std::atoi(r) != 0) std::exit(0);
#endif
  }
  ~Mpi() {
#ifdef AGGFLOW_HAVE_MPI
    if (on) MPI_Finalize();
#endif
  }
  Mpi(const Mpi&) = delete;
  Mpi& operator=(const Mpi&) = delete;
};

constexpr int kTagRecord = 1, kTagDone = 2;

}  // namespace

int sweep_command(const BatchArgs& a) {
  Mpi mpi;
  // Handlers again after MPI_Init, which may install its own.
  std::signal(SIGINT, [](int) { Simulation::interrupt_flag().store(true); });
  std::signal(SIGTERM, [](int) { Simulation::interrupt_flag().store(true); });
  const batch::StudyFile sw = batch::load_sweep(a.file);
  if (a.dry_run) {
    if (mpi.rank == 0) {
      json j = {{"base", sw.base.string()}, {"cases", json::array()}};
      for (const auto& c : sw.cases) j["cases"].push_back(case_json(sw, c));
      std::cout << j.dump(2) << '\n';
    }
    return 0;
  }
  const fs::path out = a.out_dir.empty() ? fs::path("out") / fs::path(a.file).stem() : fs::path(a.out_dir);
  batch::RunnerOptions o;
  {
    std::error_code ec;
    o.self_exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw Error("cannot find this executable (/proc/self/exe): " + ec.message());
  }
  o.base_config = sw.base;
  o.global_args = a.global_args;
  o.out_dir = out;
  o.jobs = a.jobs > 0 ? a.jobs : (mpi.on ? 1 : std::max(1, sw.jobs));
  std::error_code ec;
  fs::create_directories(out / "cases", ec);
  if (ec) throw IoError("cannot create output directory '" + out.string() + "': " + ec.message());
  std::optional<RunLock> lock;  // one writer per output directory (run_lock.hpp); rank 0 writes the tables
  if (mpi.rank == 0) lock.emplace(out, "aggflow sweep " + a.file);

  const std::size_t n = sw.cases.size();
  std::vector<Record> recs(n);
  std::vector<int> to_run;  // case indices still to run (the same list on every rank)
  std::size_t skipped = 0;
  if (mpi.rank == 0) {
    json j = {{"sweep", fs::absolute(sw.file).string()}, {"base", fs::absolute(sw.base).string()}, {"cases", json::array()}};
    for (const auto& c : sw.cases) j["cases"].push_back(case_json(sw, c));
    batch::write_atomic(out / "sweep.json", j.dump(2) + "\n");
    for (std::size_t i = 0; i < n; ++i) {
      if (sw.cases[i].ran_as >= 0) continue;  // reported from the case it ran as
      if (batch::case_is_done(o, sw.cases[i])) {
        recs[i].state = "done";
        recs[i].data = batch::record_from_summary(batch::read_summary(batch::case_dir(out, sw.cases[i].id)));
        ++skipped;
      } else {
        to_run.push_back(static_cast<int>(i));
      }
    }
    write_tables(out, sw.cases, recs);
    std::size_t merged = 0;
    for (const auto& c : sw.cases) merged += c.ran_as >= 0;
    if (!a.quiet)
      std::cerr << "aggflow sweep: " << n << " cases"
                << (merged ? " (" + std::to_string(merged) + " reported from a case of equal force ratios)" : std::string())
                << ", " << skipped << " already finished, " << to_run.size() << " to run"
                << (mpi.on ? " on " + std::to_string(mpi.size) + " MPI ranks" : " with " + std::to_string(o.jobs) + " at once")
                << " -> " << out.string() << '\n';
  }
#ifdef AGGFLOW_HAVE_MPI
  if (mpi.on) {
    int m = static_cast<int>(to_run.size());
    MPI_Bcast(&m, 1, MPI_INT, 0, MPI_COMM_WORLD);
    to_run.resize(static_cast<std::size_t>(m));
    if (m > 0) MPI_Bcast(to_run.data(), m, MPI_INT, 0, MPI_COMM_WORLD);
  }
#endif
  // This rank's share: every size-th case of the list, starting at its rank.
  std::vector<std::size_t> mine;
  for (std::size_t j = static_cast<std::size_t>(mpi.rank); j < to_run.size(); j += static_cast<std::size_t>(mpi.size))
    mine.push_back(static_cast<std::size_t>(to_run[j]));

  std::size_t finished = 0;
  auto progress = [&](std::size_t i, const Record& r) {
    if (a.quiet) return;
    ++finished;
    std::string what = r.state == "done"
                           ? (r.data.value("broke", false) ? "broke" : "survived")
                           : r.state == "failed" ? "FAILED: " + r.data.value("reason", std::string()) : r.state;
    char wall[32];
    std::snprintf(wall, sizeof wall, "%.3g", r.data.value("case_wall_time_s", 0.0));
    std::cerr << "aggflow sweep" << (mpi.on ? " [rank " + std::to_string(mpi.rank) + "]" : "") << ": " << sw.cases[i].id
              << ": " << what << " (" << wall << " s)\n";
  };
  auto apply = [&](std::size_t i, const Record& r) {
    recs[i] = r;
    write_tables(out, sw.cases, recs);
  };
  std::function<void()> poll;
  int done_ranks = 0;
  bool all_completed = true;
#ifdef AGGFLOW_HAVE_MPI
  if (mpi.on && mpi.rank == 0) {
    poll = [&] {
      int flag = 1;
      while (flag) {
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
        if (!flag) break;
        int len = 0;
        MPI_Get_count(&st, MPI_CHAR, &len);
        std::string buf(static_cast<std::size_t>(len), '\0');
        MPI_Recv(buf.data(), len, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        json m = json::parse(buf);
        if (st.MPI_TAG == kTagDone) {
          ++done_ranks;
          all_completed = all_completed && m.value("completed", false);
        } else {
          Record r{m["state"].get<std::string>(), m["data"]};
          apply(m["index"].get<std::size_t>(), r);
        }
      }
    };
  }
#endif
  bool completed = batch::run_cases(
      o, sw.cases, mine,
      [&](std::size_t i, const Record& r) {
        progress(i, r);
        if (mpi.rank == 0) {
          apply(i, r);
          return;
        }
#ifdef AGGFLOW_HAVE_MPI
        const std::string m = json{{"index", i}, {"state", r.state}, {"data", r.data}}.dump();
        MPI_Send(m.data(), static_cast<int>(m.size()), MPI_CHAR, 0, kTagRecord, MPI_COMM_WORLD);
#endif
      },
      poll);
#ifdef AGGFLOW_HAVE_MPI
  if (mpi.on) {
    if (mpi.rank != 0) {
      const std::string m = json{{"completed", completed}}.dump();
      MPI_Send(m.data(), static_cast<int>(m.size()), MPI_CHAR, 0, kTagDone, MPI_COMM_WORLD);
      return completed ? 0 : 130;
    }
    while (done_ranks < mpi.size - 1) {
      poll();
      usleep(20000);
    }
    completed = completed && all_completed;
  }
#endif
  (void)done_ranks;
  (void)all_completed;

  std::size_t n_done = 0, n_failed = 0, n_pending = 0;
  std::string first_failure;
  for (std::size_t i = 0; i < n; ++i) {
    const Record& r = sw.cases[i].ran_as < 0 ? recs[i] : recs[static_cast<std::size_t>(sw.cases[i].ran_as)];
    if (r.state == "done") ++n_done;
    else if (r.state == "failed") {
      if (n_failed++ == 0) first_failure = sw.cases[i].id + ": " + r.data.value("reason", std::string());
    } else ++n_pending;
  }
  if (!completed || n_pending > 0) {
    std::cerr << "aggflow: sweep interrupted: " << n_done << " of " << n << " cases finished, " << n_pending
              << " to run; rerun the same command to resume (finished cases are kept)\n";
    return 130;
  }
  if (!a.no_report) batch::run_report_script("sweep_report.py", {out.string()});
  if (n_failed > 0) {
    std::cerr << "aggflow: " << n_failed << " of " << n << " cases failed (listed in " << (out / "failures.csv").string()
              << "), first " << first_failure << '\n';
    return 1;
  }
  if (!a.quiet) std::cerr << "aggflow sweep: " << n << " cases finished -> " << (out / "results.csv").string() << '\n';
  return 0;
}

}  // namespace aggflow
