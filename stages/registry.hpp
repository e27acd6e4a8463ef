// The table of every stage the program knows. The CLI calls this once at start-up.
#pragma once
#include "engine/core/registry.hpp"

namespace dpiflow {
void register_all_stages(StageRegistry& registry);
}
