#include "aggflow/error.hpp"

namespace aggflow {

static std::string join(const std::vector<Diagnostic>& d) {
  std::string s;
  for (const auto& x : d) {
    if (!s.empty()) s += '\n';
    s += x.str();
  }
  return s;
}

ConfigError::ConfigError(std::vector<Diagnostic> d) : Error(join(d)), diags_(std::move(d)) {}

}  // namespace aggflow
