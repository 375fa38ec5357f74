#include "modules/simd/cpu_level.hpp"

#include <cstdlib>
#include <string>

namespace aggflow::modules::simd {

Level cpu_level(const char* tag) {
  const auto off = [&](const char* what) {
    return std::getenv(("AGGFLOW_" + std::string(tag) + "_NO_" + what).c_str()) != nullptr;
  };
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma") || off("AVX2")) return Level::generic;
  if (!__builtin_cpu_supports("avx512f") || !__builtin_cpu_supports("avx512vl") ||
      !__builtin_cpu_supports("avx512dq") || off("AVX512"))
    return Level::avx2;
  return Level::avx512;
}

const char* name(Level l) {
  switch (l) {
    case Level::avx512: return "avx512";
    case Level::avx2: return "avx2";
    default: return "generic";
  }
}

}  // namespace aggflow::modules::simd
