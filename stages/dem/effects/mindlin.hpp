// Tangential force, Mindlin & Deresiewicz 1953 (J Appl Mech 20:327) under constant normal load, Yu-group form
// (Zhu et al. 2007 Table 1), with Coulomb sliding and a spring history xi_t per contact:
//   k_t0 = 8 G* a,  xi_max = (3/2) mu_s |F_cn| / k_t0
//   |xi| <  xi_max: F_ct = -mu_s |F_cn| [1 - (1 - |xi|/xi_max)^(3/2)] xi/|xi|
//                   F_dt = -c_t sqrt(6 mu_s m* |F_cn| sqrt(1 - |xi|/xi_max) / xi_max) v_t
//   |xi| >= xi_max: F_t  = -mu_s |F_cn| xi/|xi|   (sliding; |xi| clamped to xi_max)
// xi is rotated into the current tangent plane (magnitude kept) before v_t dt is added.
#pragma once
#include <cmath>

#include "stages/dem/effects/contact_state.hpp"

namespace dpiflow::dem::effects {

inline void mindlin(ContactState& c, ContactHistory& h, const Vec3& v_t, double dt) {
  // rotate the old spring into the tangent plane, keeping its length
  const double old_len2 = h.xi.squaredNorm();
  if (old_len2 > 0) {
    Vec3 proj = h.xi - h.xi.dot(c.n) * c.n;
    const double pl2 = proj.squaredNorm();
    h.xi = pl2 > 0 ? Vec3(proj * std::sqrt(old_len2 / pl2)) : Vec3(Vec3::Zero());
  }
  h.xi += v_t * dt;
  const double mu = c.p->mu_s;
  if (mu <= 0 || c.load <= 0) {
    h.xi.setZero();
    return;
  }
  const double kt0 = 8.0 * c.p->g_star * c.a;
  const double xi_max = 1.5 * mu * c.load / kt0;
  const double len = h.xi.norm();
  if (len <= 0) {
    c.ft = -c.p->c_t * std::sqrt(6.0 * mu * c.m_star * c.load / xi_max) * v_t;
    return;
  }
  const Vec3 dir = h.xi / len;
  if (len < xi_max) {
    const double r = 1.0 - len / xi_max;
    c.ft = -mu * c.load * (1.0 - r * std::sqrt(r)) * dir -
           c.p->c_t * std::sqrt(6.0 * mu * c.m_star * c.load * std::sqrt(r) / xi_max) * v_t;
  } else {
    h.xi = xi_max * dir;
    c.ft = -mu * c.load * dir;
  }
}

}  // namespace dpiflow::dem::effects
