// Rolling friction torque (Zhou, Wright, Yang, Xu & Yu 1999, Physica A 269:536; Yu form with mu_r a length):
//   M_r,i = -mu_r |F_cn| w_t / max(|w_t|, w_eps),  w_t = tangential part of (w_i - w_j),  mu_r = mu_r' R*
// w_eps = 1 rad/s regularises the direction [choice]; the torque is limited so that it cannot reverse w_t
// within one step.
#pragma once
#include <algorithm>
#include <cmath>

#include "stages/dem/effects/contact_state.hpp"

namespace dpiflow::dem::effects {

constexpr double kRollingOmegaEps = 1.0;  // rad/s [choice]

inline void rolling(ContactState& c, const Vec3& w_rel, double inv_inertia_sum, double dt) {
  const Vec3 wt = w_rel - w_rel.dot(c.n) * c.n;
  const double wn = wt.norm();
  if (wn <= 0) return;
  double m = c.p->mu_r * c.r_star * c.load;
  // torque that would stop w_t in one step
  if (inv_inertia_sum > 0) m = std::min(m, wn / (inv_inertia_sum * dt));
  c.mr = -m * wt / std::max(wn, kRollingOmegaEps);
}

}  // namespace dpiflow::dem::effects
