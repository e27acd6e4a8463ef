// Registers the stages `coating`, `impact` and `dem`.
#pragma once
#include "engine/core/registry.hpp"

namespace dpiflow {
void register_impact_stages(StageRegistry& registry);
}  // namespace dpiflow
