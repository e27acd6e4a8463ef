// The stage declarations of this folder.
#pragma once
#include "engine/core/stage.hpp"

namespace dpiflow::impact {
StageSpec coating_stage();
StageSpec impact_stage();
StageSpec dem_stage();
}  // namespace dpiflow::impact
