// The force loop four contacts at a time (AVX2 lanes), eight or sixteen (AVX-512: one register or two side by
// side), Hertz or JKR, without the contact log: the carrier loop (consecutive entries of the drugs in range
// of a large body) and the listed pairs (consecutive entries of the in-range list). Included by
// force_loop.hpp only. The lane functions are target("avx2") or target("avx512f,avx512dq"), so the portable
// build keeps its SSE2 baseline and takes them only where the CPU has those (System::init, `lanes_`). The
// code is in force_lanes.inc, once for every width.
//
// The same results to the last bit as the scalar loop: the kernel (lane_kernel.hpp) gives each lane the
// scalar kernel's value, and what a contact adds to shared state (the particles' forces and torques, the
// guard's overlap maximum, the approach speed, the pinch flags and list) is added lane by lane in the scalar
// order afterwards. A batch the lanes cannot take exactly as the scalar loop would (a history to release,
// contacts of different kinds, i.e. another memo key) is handed back to the scalar loop untouched.
// tests/dem/force_lanes_test.cpp compares the two paths bit by bit.
#pragma once
#include "stages/dem/lane_kernel.hpp"
#if DPIFLOW_LANES
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "stages/dem/pair_memo.hpp"
#include "stages/dem/system.hpp"

namespace dpiflow::dem {

#define DPIFLOW_LANE_NS w4
#define DPIFLOW_LANE_FN DPIFLOW_AVX2
#define DPIFLOW_LANE_TARGET DPIFLOW_TARGET_AVX2
#include "stages/dem/force_lanes.inc"
#undef DPIFLOW_LANE_NS
#undef DPIFLOW_LANE_FN
#undef DPIFLOW_LANE_TARGET

#define DPIFLOW_LANE_NS w8
#define DPIFLOW_LANE_FN DPIFLOW_AVX512
#define DPIFLOW_LANE_TARGET DPIFLOW_TARGET_AVX512
#include "stages/dem/force_lanes.inc"
#undef DPIFLOW_LANE_NS

#define DPIFLOW_LANE_NS w16
#include "stages/dem/force_lanes.inc"
#undef DPIFLOW_LANE_NS
#undef DPIFLOW_LANE_FN
#undef DPIFLOW_LANE_TARGET

}  // namespace dpiflow::dem
#endif
