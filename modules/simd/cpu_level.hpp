#pragma once
// The widest vector instructions this CPU runs, for kernels compiled several times with
// `__attribute__((target(...)))` and chosen at run time: the build uses no -march, so one binary
// runs everywhere and still uses the machine's vectors.

namespace aggflow::modules::simd {

enum class Level { generic = 0, avx2 = 1, avx512 = 2 };

/// The CPU's level: AVX-512 needs F, VL and DQ; AVX2 needs FMA too. `AGGFLOW_<tag>_NO_AVX512` or
/// `AGGFLOW_<tag>_NO_AVX2` in the environment caps it (to compare the paths of one kernel).
Level cpu_level(const char* tag);

const char* name(Level l);

}  // namespace aggflow::modules::simd
