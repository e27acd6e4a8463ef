// The parameter schemas of `impact` and `coating` (names, units, defaults, ranges).
#pragma once
#include <vector>

#include "engine/core/stage.hpp"

namespace dpiflow::impact {

std::vector<ParamSpec> impact_param_specs();
std::vector<ParamSpec> coating_param_specs();
// Value at a dotted path of canonical params (nested objects, or a flat dotted key); `fallback` if absent.
const Json* find_param(const Json& params, const std::string& path);
double num_param(const Json& params, const std::string& path, double fallback);

}  // namespace dpiflow::impact
