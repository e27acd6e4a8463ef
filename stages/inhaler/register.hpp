// Stage II: carrier dynamics in the Aerolizer (`inhaler` stage). See docs/inhaler.md.
#pragma once
#include "engine/core/registry.hpp"

namespace dpiflow {
void register_inhaler_stages(StageRegistry& registry);
}
