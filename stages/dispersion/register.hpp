// The `dispersion` stage: joins an inhaler task's collision log with the surfaces of its carrier size (paper
// Eq. 6).
#pragma once
#include "engine/core/registry.hpp"

namespace dpiflow {
void register_dispersion_stages(StageRegistry& registry);
}
