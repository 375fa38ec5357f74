#pragma once
// A fresh scratch directory per test process: several checkouts (and ctest -j) run tests at once
// on one machine, so no two processes may share a path. The directories go when the process ends
// (kept with AGGFLOW_KEEP_TEST_DIRS=1, to look at what a failing test wrote), so that per-process
// names do not pile up in $TMPDIR.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace aggflow::test {

namespace detail {
struct ScratchDirs {
  std::vector<std::filesystem::path> dirs;
  ~ScratchDirs() {
    if (std::getenv("AGGFLOW_KEEP_TEST_DIRS")) return;
    for (const auto& d : dirs) {
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
    }
  }
};
inline ScratchDirs& scratch_dirs() {
  static ScratchDirs s;
  return s;
}
}  // namespace detail

/// $TMPDIR/aggflow-test-<name>-<pid>, emptied and created; removed when the process ends.
inline std::filesystem::path unique_temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("aggflow-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  detail::scratch_dirs().dirs.push_back(d);
  return d;
}

}  // namespace aggflow::test
