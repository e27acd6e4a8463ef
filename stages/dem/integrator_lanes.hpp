// Velocity Verlet four (AVX2) or eight (AVX-512) particles at a time, for System::step where the CPU has
// them (`lanes_`): the scalar loops' arithmetic in the same order per lane, so the same bits. Included by
// system.cpp only; the code is in integrator_lanes.inc, once for both widths.
#pragma once
#include "stages/dem/lane_ops8.hpp"
#if DPIFLOW_LANES
#include <cstddef>

#include "stages/dem/particles.hpp"

namespace dpiflow::dem::lanes::w4 {
#define DPIFLOW_LANE_FN DPIFLOW_AVX2
#define DPIFLOW_LANE_TARGET DPIFLOW_TARGET_AVX2
#include "stages/dem/integrator_lanes.inc"
#undef DPIFLOW_LANE_FN
#undef DPIFLOW_LANE_TARGET
}  // namespace dpiflow::dem::lanes::w4

namespace dpiflow::dem::lanes::w8 {
#define DPIFLOW_LANE_FN DPIFLOW_AVX512
#define DPIFLOW_LANE_TARGET DPIFLOW_TARGET_AVX512
#include "stages/dem/integrator_lanes.inc"
#undef DPIFLOW_LANE_FN
#undef DPIFLOW_LANE_TARGET
}  // namespace dpiflow::dem::lanes::w8
#endif
