// `dpiflow explain`: the active effects of an impact or a dem scene with the dimensionless numbers that say
// whether each matters, flagging effects included that cannot matter and effects omitted that would.
#pragma once
#include <string>
#include <vector>

#include "engine/core/json.hpp"

namespace dpiflow::impact {

struct ExplainLine {
  std::string effect;
  bool active = false;
  std::string flag;     // "" | "included but cannot matter" | "omitted but would matter" | a warning
                        // that the effect changes what the scene measures (drag: flow stripping)
  std::string numbers;  // the evidence, e.g. "Bond number F_vdw/mg = 2.3e+06"
};

std::vector<ExplainLine> explain_impact_params(const Json& canonical_impact_params);
std::vector<ExplainLine> explain_dem_scene(const Json& canonical_scene_params);
std::string format_explain(const std::vector<ExplainLine>& lines);

}  // namespace dpiflow::impact
