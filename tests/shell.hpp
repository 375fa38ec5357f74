#pragma once
// Run a shell command from a test and capture its exit code and output (stdout and stderr).
#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace aggflow::test {

/// The sanitizer build (AGGFLOW_SANITIZE) runs its commands 10-25 times slower: the tests that
/// spawn whole runs many times do fewer or shorter ones there, through the same code paths.
#ifdef AGGFLOW_SANITIZED
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

struct ShellResult {
  int code;
  std::string out;
};

inline ShellResult sh(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

/// The aggflow command line of this build with `args`.
inline ShellResult cli(const std::string& args) { return sh(std::string(AGGFLOW_CLI) + " " + args); }

}  // namespace aggflow::test
