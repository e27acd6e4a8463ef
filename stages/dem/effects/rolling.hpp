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

// Core on plain components: w_rel = w_i - w_j, n; adds nothing and leaves mr alone when w_t = 0.
[[gnu::always_inline]] inline void rolling_xyz(const double* w_rel, const double* n, double mu_r_r_star,
                                               double load, double inv_inertia_sum, double dt, double* mr) {
  const double wd = w_rel[0] * n[0] + w_rel[1] * n[1] + w_rel[2] * n[2];
  const double wt0 = w_rel[0] - wd * n[0], wt1 = w_rel[1] - wd * n[1], wt2 = w_rel[2] - wd * n[2];
  const double wn = root(wt0 * wt0 + wt1 * wt1 + wt2 * wt2);
  if (wn <= 0) return;
  double m = mu_r_r_star * load;
  // limited to the torque that would stop w_t in one step, wn / (inv_inertia_sum dt); compared without the
  // division (divisions weigh on the force loop), which is taken only when the limit applies
  const double q = inv_inertia_sum * dt;
  if (inv_inertia_sum > 0 && m * q > wn) m = wn / q;
  // -m w_t / max(|w_t|, w_eps): one division for the three components
  const double k = -m / std::max(wn, kRollingOmegaEps);
  mr[0] = k * wt0;
  mr[1] = k * wt1;
  mr[2] = k * wt2;
}

}  // namespace dpiflow::dem::effects
