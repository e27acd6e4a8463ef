#pragma once
#include "engine/core/registry.hpp"

namespace dpiflow {
// The `noop` stage: params {x, fail, sleep, crash, nan}; result {x, sum, inputs} where sum = x + the sums of
// its upstream noop tasks (so a campaign's final numbers depend on every task having run exactly as
// declared).
// The `rows` stage: N synthetic collision-shaped rows streamed through StageContext::rows
// (bench/engine_stream.sh).
void register_noop_stages(StageRegistry& registry);
}  // namespace dpiflow
