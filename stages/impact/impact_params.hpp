// The parameter schemas of `impact` and `coating` (names, units, defaults, ranges).
#pragma once
#include <vector>

#include "engine/core/stage.hpp"

namespace dpiflow::impact {

std::vector<ParamSpec> impact_param_specs();
std::vector<ParamSpec> coating_param_specs();

}  // namespace dpiflow::impact
