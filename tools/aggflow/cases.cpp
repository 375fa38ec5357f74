// The case runner shared by `aggflow sweep` and `aggflow compare` (cases.hpp, docs/studies.md).

#include "tools/aggflow/cases.hpp"

#include "aggflow/error.hpp"
#include "aggflow/files.hpp"
#include "aggflow/run_lock.hpp"
#include "aggflow/simulation.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

namespace aggflow::batch {

std::string yaml_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

std::vector<Override> parse_sets(const YAML::Node& n, const fs::path& file) {
  std::vector<Override> out;
  if (!n || n.IsNull()) return out;
  if (n.IsSequence()) {
    for (const auto& s : n) {
      if (!s.IsScalar() || s.Scalar().find('=') == std::string::npos)
        throw ConfigError(where(file, s), "a `set:` list item must be a string 'key.path=value'");
      out.push_back({s.Scalar(), mark_of(file.string(), s)});
    }
  } else if (n.IsMap()) {
    for (const auto& kv : n) out.push_back({kv.first.Scalar() + "=" + yaml_text(kv.second), mark_of(file.string(), kv.second)});
  } else {
    throw ConfigError(where(file, n), "`set:` must be a list of 'key.path=value' strings or a mapping key.path: value");
  }
  return out;
}

void flatten_overlay(const YAML::Node& n, const std::string& prefix, const fs::path& file, std::vector<Override>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n)
      flatten_overlay(kv.second, prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar(), file, out);
  } else if (!prefix.empty()) {
    out.push_back({prefix + "=" + yaml_text(n), mark_of(file.string(), n)});
  }
}

YAML::Node open_study_file(const fs::path& file, const std::string& kind, const std::vector<std::string>& keys,
                           const std::string& what_it_is, StudyFile& st, std::vector<Override>& common) {
  const YAML::Node root = load_yaml_file(file.string(), kind + " file");
  if (!root.IsMap()) throw ConfigError(file.string() + ":1:1", "a " + kind + " file is " + what_it_is);
  const std::string allowed = fmt::format("{}", fmt::join(keys, ", "));
  for (const auto& kv : root)
    if (std::find(keys.begin(), keys.end(), kv.first.Scalar()) == keys.end())
      throw ConfigError(where(file, kv.first), "unknown key '" + kv.first.Scalar() + "' in a " + kind + " file; allowed: " + allowed);
  if (!root["base"] || !root["base"].IsScalar())
    throw ConfigError(file.string() + ":1:1", "`base:` (the run config, relative to the " + kind + " file) is required");
  st.kind = kind;
  st.file = file;
  st.base = (file.parent_path() / root["base"].Scalar()).lexically_normal();
  if (const std::string why = path_problem(st.base); !why.empty())
    throw ConfigError(where(file, root["base"]), "base config '" + st.base.string() + "' " + why);
  if (const YAML::Node j = root["jobs"]) {
    if (!j.IsScalar() || !YAML::convert<int>::decode(j, st.jobs) || st.jobs < 1)
      throw ConfigError(where(file, j), "`jobs:` must be a positive integer (cases run at once), got '" + yaml_text(j) + "'");
  }
  common = parse_sets(root["set"], file);
  return root;
}

std::string study_kind(const YAML::Node& root) {
  if (!root.IsMap() || !root["base"]) return "";
  return root["variants"] ? "compare" : "sweep";
}

std::string sanitize_id(const std::string& s) {
  std::string r;
  for (char c : s) r += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-' || c == '_') ? c : '-';
  return r;
}

nlohmann::json read_summary(const fs::path& dir) {
  std::ifstream f(dir / "summary.json");
  if (!f) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(f);
  } catch (const std::exception&) {
    return nlohmann::json::object();  // truncated (killed while writing): the case runs again
  }
}

namespace {

nlohmann::json case_json(const RunnerOptions& o, const Case& c) {
  return {{"id", c.id}, {"base", fs::absolute(o.base_config).lexically_normal().string()}, {"sets", c.sets}, {"axes", c.axes}};
}

bool is_done_status(const nlohmann::json& s) {
  const std::string st = s.value("status", "");
  return st == "completed" || st == "stopped";
}

// A study input for results.csv: the value the config asked for, else the one the run resolved.
nlohmann::json study_value(const nlohmann::json& s, const char* key) {
  if (s.contains("config") && s["config"].contains("study") && s["config"]["study"].contains(key) &&
      !s["config"]["study"][key].is_null())
    return s["config"]["study"][key];
  if (s.contains("study") && s["study"].contains(key)) return s["study"][key];
  return nullptr;
}

std::string last_line(const fs::path& p) {
  std::ifstream f(p);
  std::string line, last;
  while (std::getline(f, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

}  // namespace

bool same_case(const RunnerOptions& o, const Case& c) {
  std::ifstream f(case_dir(o.out_dir, c.id) / "case.json");
  if (!f) return false;
  try {
    return nlohmann::json::parse(f) == case_json(o, c);  // else the sweep file changed this case
  } catch (const std::exception&) {
    return false;
  }
}

bool case_is_done(const RunnerOptions& o, const Case& c) {
  return same_case(o, c) && is_done_status(read_summary(case_dir(o.out_dir, c.id)));
}

nlohmann::json record_from_summary(const nlohmann::json& s) {
  nlohmann::json r = nlohmann::json::object();
  r["status"] = s.value("status", "");
  for (const char* k : {"aggregate", "ffp_max_N", "fn_ratio", "ft_ratio"}) r[k] = study_value(s, k);
  for (const char* k : {"df_initial", "df_final", "df_mean_last_rotation", "broke", "breakage_time_s", "df_before_breakage",
                        "steps", "strain", "simulated_time_s", "wall_time_s", "time_per_step_s"})
    r[k] = s.contains(k) ? s[k] : nlohmann::json(nullptr);
  if (s.contains("message")) r["reason"] = s["message"];
  return r;
}

void write_atomic(const fs::path& path, const std::string& text) { write_file_atomic(path, text); }

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string r = "\"";
  for (char c : s) {
    if (c == '"') r += '"';
    r += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return r + "\"";
}

std::string csv_number(const nlohmann::json& v) {
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.10g", v.get<double>());
    return buf;
  }
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_string()) return v.get<std::string>();
  return "";
}

bool run_cases(const RunnerOptions& o, const std::vector<Case>& cases, const std::vector<std::size_t>& todo,
               const std::function<void(std::size_t, const Record&)>& on_done, const std::function<void()>& poll) {
  struct Running {
    std::size_t index;
    std::chrono::steady_clock::time_point start;
    bool resumed;
  };
  std::map<pid_t, Running> running;
  std::size_t next = 0;
  std::vector<std::size_t> again;  // cases whose checkpoint was refused: run from the start
  bool told_to_stop = false;
  std::string io_failure;  // a case that could not write its outputs (exit 4): the others would not either
  auto& interrupted = Simulation::interrupt_flag();
  const pid_t parent = getpid();
  const bool set_omp = std::getenv("OMP_NUM_THREADS") == nullptr;

  auto start = [&](std::size_t i, bool fresh) {
    const Case& c = cases[i];
    const fs::path d = case_dir(o.out_dir, c.id);
    std::error_code ec;
    fs::create_directories(d, ec);
    if (ec) throw IoError("cannot create '" + d.string() + "': " + ec.message());
    // A case that a killed sweep left running (it got SIGTERM and is writing its checkpoint) still
    // holds its directory's lock: wait until it has gone, so that what it leaves is looked at whole.
    { const RunLock probe(d, "aggflow sweep (waiting to start case " + c.id + ")", 60.0); }
    // An interrupted case of this same sweep continues from its checkpoint (docs/checkpoint.md).
    const bool resume = !fresh && same_case(o, c) && fs::exists(d / Simulation::kCheckpointFile);
    if (!resume) fs::remove(d / Simulation::kCheckpointFile, ec);
    fs::remove(d / "summary.json", ec);  // a stale summary must not make an unfinished case look done
    write_atomic(d / "case.json", case_json(o, c).dump(2) + "\n");
    std::vector<std::string> args{o.self_exe.string()};
    for (const auto& g : o.global_args) args.push_back(g);
    if (resume) {
      for (const char* a : {"resume", "--quiet"}) args.emplace_back(a);
      args.push_back(d.string());
    } else {
      for (const char* a : {"run", "--quiet"}) args.emplace_back(a);
      args.push_back(o.base_config.string());
      for (const auto& s : c.sets) {
        args.emplace_back("--set");
        args.push_back(s);
      }
      args.emplace_back("--out");
      args.push_back(d.string());
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string log = (d / "stderr.log").string();
    const pid_t pid = fork();
    if (pid < 0) throw Error("fork failed for case '" + c.id + "'");
    if (pid == 0) {
      // The child: stop with the sweep even if it is killed with SIGKILL (the case then records
      // `interrupted` and runs again on resume).
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(130);
      signal(SIGINT, SIG_DFL);
      signal(SIGTERM, SIG_DFL);
      int fd = open(log.c_str(), O_WRONLY | O_CREAT | (resume ? O_APPEND : O_TRUNC), 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
        close(fd);
      }
      int devnull = open("/dev/null", O_RDONLY);
      if (devnull >= 0) dup2(devnull, 0);
      if (set_omp) setenv("OMP_NUM_THREADS", "1", 1);  // 50 particles: one thread per case, N cases at once
      // A case directory that a killed sweep's case is still leaving: wait for its lock (run_lock.hpp).
      setenv("AGGFLOW_LOCK_WAIT_S", "60", 0);
      // A case is one process even when the sweep runs under mpirun (its ranks take cases).
      setenv("AGGFLOW_NO_MPI", "1", 1);
      execv(argv[0], argv.data());
      _exit(127);
    }
    running[pid] = {i, std::chrono::steady_clock::now(), resume};
  };

  auto finish = [&](pid_t pid, int st) {
    const Running r = running[pid];
    running.erase(pid);
    const Case& c = cases[r.index];
    const fs::path d = case_dir(o.out_dir, c.id);
    const nlohmann::json s = read_summary(d);
    Record rec;
    rec.data = record_from_summary(s);
    const int code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    if (r.resumed && code == 2 && !told_to_stop) {
      // The checkpoint was refused (another build, corrupt): the case runs again from the start.
      again.push_back(r.index);
      return;
    }
    rec.data["exit_code"] = code;
    rec.data["case_wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
    if (code == 0 && is_done_status(s)) {
      rec.state = "done";
    } else if (told_to_stop && (code == 130 || (WIFSIGNALED(st) && (WTERMSIG(st) == SIGTERM || WTERMSIG(st) == SIGINT)))) {
      rec.state = "interrupted";
    } else {
      rec.state = "failed";
      std::string reason = rec.data.value("reason", "");
      std::string err = last_line(d / "stderr.log");
      if (err.rfind("aggflow: ", 0) == 0) err = err.substr(9);
      if (!err.empty()) reason = err;  // the run's own one-line reason (aggflow: ...)
      if (WIFSIGNALED(st)) reason = "killed by signal " + std::to_string(WTERMSIG(st)) + (reason.empty() ? "" : ": " + reason);
      if (code == 127) reason = "cannot execute " + o.self_exe.string();
      if (reason.empty() && code == 4) reason = "could not write its outputs (exit 4; nor its stderr.log: disk full?)";
      if (reason.empty()) reason = "exit code " + std::to_string(code) + ", status '" + rec.data.value("status", "") + "'";
      rec.data["reason"] = reason;
      if (code == 4 && io_failure.empty()) io_failure = "case " + c.id + ": " + reason;  // exit 4: I/O failure
    }
    on_done(r.index, rec);
  };

  while (true) {
    if (interrupted.load() && !told_to_stop) {
      told_to_stop = true;
      for (const auto& [pid, r] : running) kill(pid, SIGTERM);
    }
    while (!told_to_stop && io_failure.empty() && running.size() < static_cast<std::size_t>(std::max(1, o.jobs)) &&
           (!again.empty() || next < todo.size())) {
      if (!again.empty()) {
        start(again.back(), true);
        again.pop_back();
      } else {
        start(todo[next++], false);
      }
    }
    if (running.empty() && (told_to_stop || !io_failure.empty() || (again.empty() && next >= todo.size()))) break;
    bool reaped = false;
    for (auto it = running.begin(); it != running.end();) {
      int st = 0;
      const pid_t pid = it->first;
      ++it;
      pid_t w;
      do {
        w = waitpid(pid, &st, WNOHANG);
      } while (w < 0 && errno == EINTR);
      if (w == pid) {
        finish(pid, st);
        reaped = true;
      }
    }
    if (poll) poll();
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!io_failure.empty() && !told_to_stop)
    throw IoError(io_failure + "; no further case is started (rerun the same command to resume once the output "
                               "directory is writable again)");
  return !told_to_stop;
}

bool run_report_script(const std::string& script, const std::vector<std::string>& args) {
  std::string tools;
  if (const char* t = std::getenv("AGGFLOW_TOOLS_DIR")) tools = t;
#ifdef AGGFLOW_TOOLS_DIR_DEFAULT
  if (tools.empty()) tools = AGGFLOW_TOOLS_DIR_DEFAULT;
#endif
  const fs::path path = fs::path(tools) / script;
  if (tools.empty() || !fs::exists(path)) {
    std::cerr << "aggflow: warning: report script " << script << " not found (set AGGFLOW_TOOLS_DIR); tables only\n";
    return false;
  }
  std::string py;
  if (const char* p = std::getenv("AGGFLOW_PYTHON")) py = p;
  if (py.empty()) py = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> a{py, path.string()};
  a.insert(a.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    execvp(argv[0], argv.data());
    _exit(127);
  }
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    std::cerr << "aggflow: warning: " << script << " did not finish (exit " << (WIFEXITED(st) ? WEXITSTATUS(st) : -1)
              << "; python3 with numpy/matplotlib missing?); the CSV/Markdown tables written by the command are kept\n";
    return false;
  }
  return true;
}

}  // namespace aggflow::batch
