#pragma once
// A fresh scratch directory per test process: several checkouts (and ctest -j) run tests at once
// on one machine, so no two processes may share a path.
#include <unistd.h>

#include <filesystem>
#include <string>

namespace aggflow::test {

/// $TMPDIR/aggflow-test-<name>-<pid>, emptied and created.
inline std::filesystem::path unique_temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("aggflow-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace aggflow::test
