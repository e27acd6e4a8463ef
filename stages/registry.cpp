#include "stages/registry.hpp"

#ifdef DPIFLOW_HAVE_STAGE_COMMAND
#include "stages/command/register.hpp"
#endif
#ifdef DPIFLOW_HAVE_STAGE_NOOP
#include "stages/noop/register.hpp"
#endif
#ifdef DPIFLOW_HAVE_STAGE_IMPACT
#include "stages/impact/register.hpp"
#endif
#ifdef DPIFLOW_HAVE_STAGE_SURFACE
#include "stages/surface/register.hpp"
#endif
#ifdef DPIFLOW_HAVE_STAGE_INHALER
#include "stages/inhaler/register.hpp"
#endif
#ifdef DPIFLOW_HAVE_STAGE_DISPERSION
#include "stages/dispersion/register.hpp"
#endif

namespace dpiflow {

void register_all_stages([[maybe_unused]] StageRegistry& registry) {
#ifdef DPIFLOW_HAVE_STAGE_COMMAND
  register_command_stages(registry);
#endif
#ifdef DPIFLOW_HAVE_STAGE_NOOP
  register_noop_stages(registry);
#endif
#ifdef DPIFLOW_HAVE_STAGE_IMPACT
  register_impact_stages(registry);
#endif
#ifdef DPIFLOW_HAVE_STAGE_SURFACE
  register_surface_stages(registry);
#endif
#ifdef DPIFLOW_HAVE_STAGE_INHALER
  register_inhaler_stages(registry);
#endif
#ifdef DPIFLOW_HAVE_STAGE_DISPERSION
  register_dispersion_stages(registry);
#endif
}

}  // namespace dpiflow
