#pragma once
// Shared by `aggflow sweep` and `aggflow compare`: a case is one `aggflow run` of a base config with
// a list of `--set` overrides, run as a subprocess of this same binary into OUT/cases/<id>/.
// The runner keeps N subprocesses going, records each one's outcome and never lets one case's
// failure (exit code, signal, numerical blow-up) stop the others (docs/studies.md).
// `aggflow validate` expands the same files (load_sweep in sweep.cpp, load_compare in compare.cpp)
// and checks every case without running it.

#include "aggflow/yaml_file.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace aggflow::batch {

namespace fs = std::filesystem;

/// One `key.path=value` override of a case and where the sweep or compare file gives it.
struct Override {
  std::string set;
  SourceMark mark;
};

struct Case {
  std::string id;                 ///< directory name under cases/ and the `case` column
  std::vector<std::string> sets;  ///< `key.path=value` overrides, in order (common ones first)
  std::vector<SourceMark> marks;  ///< where each of `sets` was written (same order)
  nlohmann::json axes = nlohmann::json::object();  ///< axis key -> value (as given), for reports
  /// With `merge_equal_ratios`: the index of the case that runs for this one (it differs from this
  /// one only in (Ff/p)max, so that the inertia-free run is the same in strain); -1: runs itself.
  int ran_as = -1;
  double ffp_max_N = 0.0;  ///< this case's (Ff/p)max where merge_equal_ratios needs it, N
  void add(const Override& o) {
    sets.push_back(o.set);
    marks.push_back(o.mark);
  }
};

/// A sweep or compare file expanded into its cases (formats: docs/studies.md).
struct StudyFile {
  std::string kind;  ///< "sweep" or "compare"
  fs::path file, base;
  std::vector<Case> cases;
  int jobs = 0;  ///< the file's `jobs:` (0: not given)
};

/// "compare" for a YAML map with `base:` and `variants:`, "sweep" for one with `base:` otherwise,
/// "" for anything else (a run config has no `base:`).
std::string study_kind(const YAML::Node& root);
/// Parse and expand a sweep file (throws ConfigError at FILE:LINE:COLUMN).
StudyFile load_sweep(const fs::path& file);
/// Parse and expand a compare file (throws ConfigError at FILE:LINE:COLUMN).
StudyFile load_compare(const fs::path& file);

/// What became of one case. `state`: done (status completed/stopped), failed, interrupted, pending.
struct Record {
  std::string state = "pending";
  nlohmann::json data = nlohmann::json::object();  ///< see record_from_summary()
};

struct RunnerOptions {
  fs::path self_exe;                     ///< this binary (/proc/self/exe)
  fs::path base_config;                  ///< the run config every case starts from
  std::vector<std::string> global_args;  ///< passed before `run` (e.g. --plugin P)
  fs::path out_dir;                      ///< cases go to out_dir/cases/<id>
  int jobs = 1;
};

/// YAML value -> the text `--set key=value` takes (scalars as written, other nodes in flow style).
std::string yaml_text(const YAML::Node& n);
/// "FILE:LINE:COLUMN" of a node of file f (for diagnostics).
inline std::string where(const fs::path& f, const YAML::Node& n) { return mark_of(f.string(), n).str(); }
/// A `set:` block of `file`: a list of "key=value" strings or a mapping key: value (YAML values).
std::vector<Override> parse_sets(const YAML::Node& n, const fs::path& file);
/// A config overlay (mapping) of `file` flattened to overrides: maps merge key by key, lists and
/// scalars replace.
void flatten_overlay(const YAML::Node& n, const std::string& prefix, const fs::path& file, std::vector<Override>& out);
/// What a sweep and a compare file share: a mapping of the `keys` allowed for its kind ("sweep",
/// "compare"; `what_it_is` says what the mapping holds), `base:` (relative to the file), `jobs:`
/// (a positive integer) and `set:`. Fills st.kind, file, base, jobs; returns the file's root and
/// the common overrides in `common`.
YAML::Node open_study_file(const fs::path& file, const std::string& kind, const std::vector<std::string>& keys,
                           const std::string& what_it_is, StudyFile& st, std::vector<Override>& common);
/// Characters allowed in a case id: [A-Za-z0-9.+-_]; others become '-'.
std::string sanitize_id(const std::string& s);

/// The case's directory.
inline fs::path case_dir(const fs::path& out, const std::string& id) { return out / "cases" / id; }
/// True if OUT/cases/<id>/case.json matches this case (same base config and overrides).
bool same_case(const RunnerOptions& o, const Case& c);
/// True if OUT/cases/<id>/summary.json says completed/stopped and case.json matches this case.
bool case_is_done(const RunnerOptions& o, const Case& c);
/// The fields of summary.json that results.csv and the reports need, plus state/status/reason.
nlohmann::json record_from_summary(const nlohmann::json& summary);
/// Reads OUT/cases/<id>/summary.json (empty object if missing or unreadable).
nlohmann::json read_summary(const fs::path& dir);

/// Runs cases[i] for every i in `todo`, at most o.jobs at a time. `on_done(i, record)` is called as
/// each finishes; `poll()` is called between checks (MPI message handling). Returns false if the
/// run was interrupted (SIGINT/SIGTERM: running cases are told to stop and are left `interrupted`).
bool run_cases(const RunnerOptions& o, const std::vector<Case>& cases, const std::vector<std::size_t>& todo,
               const std::function<void(std::size_t, const Record&)>& on_done, const std::function<void()>& poll = {});

/// Writes `text` to `path` atomically (temporary file in the same directory, then rename).
void write_atomic(const fs::path& path, const std::string& text);
/// CSV field: quoted when it contains a comma, quote or newline.
std::string csv_field(const std::string& s);
/// A number as results.csv writes it (%.10g), or empty for null/missing.
std::string csv_number(const nlohmann::json& v);

/// Runs a report script with /usr/bin/python3 (or $AGGFLOW_PYTHON); warns and returns false if it
/// cannot (no python, no matplotlib, script failed). Never throws.
bool run_report_script(const std::string& script, const std::vector<std::string>& args);

}  // namespace aggflow::batch
