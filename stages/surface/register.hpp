// The `surface` stage: response surfaces f(v, theta) fitted per carrier diameter to the impact results.
#pragma once
#include "engine/core/registry.hpp"

namespace dpiflow {
void register_surface_stages(StageRegistry& registry);

namespace surface {
// The declaration (also used by tests, which call spec.run on hand-built inputs).
StageSpec surface_stage_spec();
}  // namespace surface
}  // namespace dpiflow
