#include "modules/builtin.hpp"
#include "modules/generators/empty.hpp"
#include "modules/generators/generators.hpp"

namespace aggflow::modules {

void register_generators(Registries& r) {
  r.generators.add<generators::TunableFractal>(
      "tunable_fractal", "fractal aggregate grown sphere by sphere towards a target Df (docs/aggregates.md)", "aggregates.md");
  r.generators.add<generators::FromFile>(
      "from_file", "aggregate read from CSV (x,y,z[,r], m) or a frame of an earlier run's H5MD output", "aggregates.md");
  r.generators.add<aggflow::generators::Empty>("empty", "no particles: flow-only runs (lattice validation, benchmarks)",
                                      "aggregates.md");
}

}  // namespace aggflow::modules
