// Tangential force, Mindlin & Deresiewicz 1953 (J Appl Mech 20:327) under constant normal load, Yu-group form
// (Zhu et al. 2007 Table 1), with Coulomb sliding and a spring history xi_t per contact:
//   k_t0 = 8 G* a,  xi_max = (3/2) mu_s |F_cn| / k_t0
//   |xi| <  xi_max: F_ct = -mu_s |F_cn| [1 - (1 - |xi|/xi_max)^(3/2)] xi/|xi|
//                   F_dt = -c_t sqrt(6 mu_s m* |F_cn| sqrt(1 - |xi|/xi_max) / xi_max) v_t
//   |xi| >= xi_max: F_t  = -mu_s |F_cn| xi/|xi|   (sliding; |xi| clamped to xi_max)
// xi is rotated into the current tangent plane (magnitude kept) before v_t dt is added.
// Evaluated without the load under the root of F_dt: 6 mu_s m* |F_cn| / xi_max = 4 m* k_t0, so
//   F_dt = -2 c_t sqrt(8 G* m*) sqrt(a) (1 - |xi|/xi_max)^(1/4) v_t.
#pragma once
#include <cmath>

#include "stages/dem/effects/contact_state.hpp"

namespace dpiflow::dem::effects {

// 2 c_t sqrt(8 G* m*): the tangential damping coefficient without sqrt(a) (constant for a pair of particles)
inline double mindlin_damping_coefficient(const PairParams& p, double m_star) {
  return 2.0 * p.c_t * root(8.0 * p.g_star * m_star);
}

// Core on plain components: xi (in/out), n, v_t; returns the force in f. ct = mindlin_damping_coefficient().
[[gnu::always_inline]] inline void mindlin_xyz(double* xi, const double* n, const double* vt, double mu,
                                               double g_star, double ct, double a, double sqrt_a, double load,
                                               double dt, double* f) {
  // rotate the old spring into the tangent plane, keeping its length
  double x0 = xi[0], x1 = xi[1], x2 = xi[2];
  const double old_len2 = x0 * x0 + x1 * x1 + x2 * x2;
  if (old_len2 > 0) {
    const double xn = x0 * n[0] + x1 * n[1] + x2 * n[2];
    x0 -= xn * n[0];
    x1 -= xn * n[1];
    x2 -= xn * n[2];
    const double pl2 = x0 * x0 + x1 * x1 + x2 * x2;
    if (pl2 > 0) {
      const double k = root(old_len2 / pl2);
      x0 *= k;
      x1 *= k;
      x2 *= k;
    } else {
      x0 = x1 = x2 = 0;
    }
  }
  x0 += vt[0] * dt;
  x1 += vt[1] * dt;
  x2 += vt[2] * dt;
  if (mu <= 0 || load <= 0) {
    xi[0] = xi[1] = xi[2] = 0;
    f[0] = f[1] = f[2] = 0;
    return;
  }
  const double ml = mu * load;
  // 1 / xi_max: one division where len / xi_max, xi_max / len and ml / xi_max took three (divisions and roots
  // weigh on the force loop more than their instruction count)
  const double inv_xi_max = 8.0 * g_star * a / (1.5 * ml);
  const double len2 = x0 * x0 + x1 * x1 + x2 * x2;
  const double cd = ct * sqrt_a;  // damping coefficient at |xi| = 0
  if (len2 <= 0) {
    xi[0] = xi[1] = xi[2] = 0;
    f[0] = -cd * vt[0];
    f[1] = -cd * vt[1];
    f[2] = -cd * vt[2];
    return;
  }
  const double len = root(len2);
  const double u = len * inv_xi_max;  // |xi| / xi_max
  if (u < 1.0) {
    const double r = 1.0 - u;
    const double sr = root(r);
    const double fs = ml * (1.0 - r * sr) / len;  // along -xi
    const double fd = cd * root(sr);              // along -v_t
    f[0] = -fs * x0 - fd * vt[0];
    f[1] = -fs * x1 - fd * vt[1];
    f[2] = -fs * x2 - fd * vt[2];
  } else {
    const double k = 1.0 / u;  // xi_max / |xi|
    x0 *= k;
    x1 *= k;
    x2 *= k;
    const double fs = ml * inv_xi_max;
    f[0] = -fs * x0;
    f[1] = -fs * x1;
    f[2] = -fs * x2;
  }
  xi[0] = x0;
  xi[1] = x1;
  xi[2] = x2;
}

inline void mindlin(ContactState& c, ContactHistory& h, const Vec3& v_t, double dt) {
  double f[3];
  mindlin_xyz(h.xi.data(), c.n.data(), v_t.data(), c.p->mu_s, c.p->g_star,
              mindlin_damping_coefficient(*c.p, c.m_star), c.a, c.sqrt_a, c.load, dt, f);
  c.ft = Vec3(f[0], f[1], f[2]);
}

}  // namespace dpiflow::dem::effects
