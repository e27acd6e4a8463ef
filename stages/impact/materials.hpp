// Material presets of docs/physics-stage1.md table 2.2 (`material: NAME` in a workflow resolves them). Each
// is a parameter group: density, hamaker, youngs_modulus (physical profile), poisson, friction,
// rolling_friction, damping, surface_energy.
#pragma once
#include "engine/core/json.hpp"

namespace dpiflow::impact {

// {"lactose": {...}, "mannitol": {...}, "wall": {...}, "polystyrene": {...}, "salbutamol": {...}}
Json material_presets();

}  // namespace dpiflow::impact
