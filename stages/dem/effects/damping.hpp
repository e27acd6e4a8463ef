// Nonlinear viscous normal damping, Yu-group form (Zhu, Zhou, Yang & Yu 2007, Chem Eng Sci 62:3378, Table 1):
//   F_dn = -c_n sqrt(6 m* E* sqrt(R* delta)) v_n       (sqrt(R* delta) = a; with JKR the JKR contact radius
//   a), evaluated as -c_n sqrt(6 m* E*) sqrt(a) v_n with sqrt(a) from the normal law.
// This is Tsuji et al. 1992's model with alpha = 2.121 c_n; the restitution coefficient depends on c_n only
// (docs/physics-stage1.md, table of e against c_n). Not clipped: the net normal force may turn attractive.
#pragma once
#include <cmath>

#include "stages/dem/effects/contact_state.hpp"

namespace dpiflow::dem::effects {

// coefficient of v_n without sqrt(a): c_n sqrt(6 m* E*) (constant for a pair of particles)
inline double damping_coefficient(const PairParams& p, double m_star) {
  return p.c_n * root(6.0 * m_star * p.e_star);
}

// coefficient = damping_coefficient(*c.p, c.m_star), which the force loop keeps per pair
inline void damping(ContactState& c, double coefficient, double v_n) {
  c.fn -= coefficient * c.sqrt_a * v_n;
}

}  // namespace dpiflow::dem::effects
