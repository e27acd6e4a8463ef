// The force loop's memo of per-pair constants (PairMemo, contact_state.hpp): what it holds for a new key.
// Shared by the scalar kernel (force_loop.hpp) and its four-lane form (force_lanes.hpp, lane_kernel.hpp).
#pragma once
#include "stages/dem/effects/contact_state.hpp"
#include "stages/dem/effects/damping.hpp"
#include "stages/dem/effects/flags.hpp"
#include "stages/dem/effects/mindlin.hpp"
#include "stages/dem/effects/vdw.hpp"

namespace dpiflow::dem {

// The memo's constants for a new key (contact_state.hpp, PairMemo).
template <unsigned F, bool Wall>
[[gnu::always_inline]] inline void refresh_memo(PairMemo& memo, const PairParams* p, double ri, double rj,
                                                double inv_m, double mi, [[maybe_unused]] double h_min) {
  memo.p = p;
  memo.ri = ri;
  memo.rj = rj;
  memo.inv_m = inv_m;
  memo.mi = mi;
  if constexpr (Wall)
    memo.r_star = ri;
  else
    memo.r_star = ri * rj / (ri + rj);
  memo.m_star = inv_m > 0 ? 1.0 / inv_m : mi;
  if constexpr ((F & kDamping) != 0) memo.damping = effects::damping_coefficient(*p, memo.m_star);
  if constexpr ((F & kMindlin) != 0) memo.mindlin = effects::mindlin_damping_coefficient(*p, memo.m_star);
  if constexpr ((F & kVdw) != 0) {
    if (p->hamaker > 0) {
      if constexpr (Wall)
        memo.vdw_min = effects::vdw_sphere_plane(p->hamaker, ri, h_min);
      else
        memo.vdw_min = effects::vdw_sphere_sphere(p->hamaker, ri, rj, h_min);
    }
  }
}

}  // namespace dpiflow::dem
