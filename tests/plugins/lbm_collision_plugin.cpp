// Test plugin: adds a collision operator to the lattice-Boltzmann flows (BGK under another name).
#include <aggflow/plugin.hpp>

#include "modules/flow/lbm/solver_kernel.hpp"

namespace {
template <class T>
struct PluginBgk : aggflow::lbm::Bgk<T> {
  using aggflow::lbm::Bgk<T>::Bgk;
};
}  // namespace

AGGFLOW_PLUGIN("test_lbm_collision", "0.1")
extern "C" void aggflow_plugin_register(aggflow::Registries* r) {
  aggflow::lbm::add_collision<PluginBgk>(*r, "test_plugin_bgk", "test: BGK from a plugin");
}
