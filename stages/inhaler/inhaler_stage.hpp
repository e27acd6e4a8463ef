// The `inhaler` stage: declaration, params -> InhalerConfig, and one complete run -> StageOutput.
#pragma once
#include <functional>
#include <memory>

#include "engine/core/stage.hpp"
#include "stages/dem/flow/flow_field.hpp"
#include "stages/inhaler/collision_log.hpp"
#include "stages/inhaler/inhaler_config.hpp"

namespace dpiflow::inhaler {

StageSpec inhaler_stage_spec();
// Canonical params (defaults applied, SI) -> config. Throws StageError naming the key on bad values.
InhalerConfig config_from_params(const Json& params);
// The flow field a config names (swirl or lattice), at the config's inlet velocity.
std::unique_ptr<dem::FlowField> make_flow(const InhalerConfig& cfg);
// One whole run: inject, track, log. progress(fraction) returning false cancels.
RunLog run_inhaler(const InhalerConfig& cfg, const std::function<bool(double)>& progress = {});
// Summary + typed rows. With `ctx`, the collision rows go to ctx->rows("inhaler_collision") (streamed by a
// worker) instead of the output's tables.
StageOutput make_output(const InhalerConfig& cfg, const RunLog& log, StageContext* ctx = nullptr);

}  // namespace dpiflow::inhaler
