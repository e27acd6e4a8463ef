#include "stages/impact/register.hpp"

#include "stages/impact/impact_stages.hpp"

namespace dpiflow {

void register_impact_stages(StageRegistry& registry) {
  registry.add(impact::coating_stage());
  registry.add(impact::impact_stage());
  registry.add(impact::dem_stage());
}

}  // namespace dpiflow
