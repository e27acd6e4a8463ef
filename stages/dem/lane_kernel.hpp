// The contact kernel (Hertz or JKR) on four contacts at once (AVX2 lanes), eight or sixteen (AVX-512), for
// the force loop's lanes (force_lanes.hpp): System::interact<F, false> of force_loop.hpp with every branch
// turned into a blend of both of its sides and every operation in the scalar code's order, so that each lane
// gives the scalar kernel's bits (add, sub, mul, div and sqrt are correctly rounded, whether scalar or
// packed; the portable build has no fused multiply-add). The effects' scalar sources are the reference:
// hertz.hpp, jkr.hpp, damping.hpp, mindlin.hpp (mindlin_xyz), rolling.hpp (rolling_xyz), vdw.hpp
// (vdw_sphere_sphere). It reads and writes no memory: the callers load the contacts and store the results in
// the scalar order.
#pragma once
#include "stages/dem/lane_ops16.hpp"
#if DPIFLOW_LANES
#include <cmath>
#include <numbers>

#include "stages/dem/effects/contact_state.hpp"
#include "stages/dem/effects/flags.hpp"
#include "stages/dem/effects/rolling.hpp"
#include "stages/dem/material.hpp"

// The code is in lane_kernel.inc, once for both widths.
namespace dpiflow::dem::lanes::w4 {
#define DPIFLOW_LANE_FN DPIFLOW_AVX2
#include "stages/dem/lane_kernel.inc"
#undef DPIFLOW_LANE_FN
}  // namespace dpiflow::dem::lanes::w4

namespace dpiflow::dem::lanes::w8 {
#define DPIFLOW_LANE_FN DPIFLOW_AVX512
#include "stages/dem/lane_kernel.inc"
#undef DPIFLOW_LANE_FN
}  // namespace dpiflow::dem::lanes::w8

namespace dpiflow::dem::lanes::w16 {
#define DPIFLOW_LANE_FN DPIFLOW_AVX512
#include "stages/dem/lane_kernel.inc"
#undef DPIFLOW_LANE_FN
}  // namespace dpiflow::dem::lanes::w16
#endif
