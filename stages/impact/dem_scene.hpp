// The generic DEM scene of the `dem` stage and `dpiflow dem SCENE.yaml`. Scene keys (all SI or with units):
//   materials: {NAME: {density, youngs_modulus, poisson, hamaker, friction, rolling_friction, damping,
//                      surface_energy}}
//   particles: [{position: [x, y, z], diameter, material, velocity: [..], spin: [..], fixed: false}]
//   generate:  [{count, diameter, material, box: [[x0, y0, z0], [x1, y1, z1]], velocity: [..], seed}]
//   walls:     [{type: plane, point: [..], normal: [..], material}]
//   flow:      {type: uniform | linear_shear, velocity: [..], thickness}      (for drag)
//   effects:   [hertz, damping, ...];  gravity: [gx, gy, gz];  duration;  dt (0 = derived);  dt_factor;
//   dt_rule (launch | adaptive); steps_per_contact (30); h_min; h_cut; expected_speed (for the Hertz
//   time-step check; 0 = the largest initial speed)
//   outputs:   {final_state: true, contacts: true, vtk_interval: 0, vtk_format: legacy | vtp}
#pragma once
#include <string>
#include <vector>

#include "engine/core/stage.hpp"
#include "stages/dem/system.hpp"

namespace dpiflow::impact {

// Largest speed (m/s) a scene's particles or flow may have at input (docs/workflow.md, "Limits of input").
inline constexpr double kMaxSceneSpeed = 1e4;

std::vector<ParamSpec> dem_scene_param_specs();
// Converts quantities with units inside materials/particles/generate/walls/flow to SI; reports bad entries.
Json normalize_dem_scene(const Json& params, std::vector<Diagnostic>& problems);
// Builds the system described by canonical scene params (throws StageError naming the key on bad input).
void build_dem_scene(const Json& params, dem::System& s, double* dt, std::vector<std::string>* warnings);
StageOutput run_dem_scene(const StageInput& in, StageContext& ctx);

}  // namespace dpiflow::impact
