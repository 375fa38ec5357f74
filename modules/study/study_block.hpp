#pragma once
// The study block resolver (docs/study.md): registered with the built-in components.

#include "aggflow/registry.hpp"

namespace aggflow::modules {

void register_study(Registries& r);

}  // namespace aggflow::modules
