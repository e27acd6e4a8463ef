// Nonlinear viscous normal damping, Yu-group form (Zhu, Zhou, Yang & Yu 2007, Chem Eng Sci 62:3378, Table 1):
//   F_dn = -c_n sqrt(6 m* E* sqrt(R* delta)) v_n       (sqrt(R* delta) = a; with JKR the JKR contact radius
//   a)
// This is Tsuji et al. 1992's model with alpha = 2.121 c_n; the restitution coefficient depends on c_n only
// (docs/physics-stage1.md, table of e against c_n). Not clipped: the net normal force may turn attractive.
#pragma once
#include <cmath>

#include "stages/dem/effects/contact_state.hpp"

namespace dpiflow::dem::effects {

inline void damping(ContactState& c, double v_n) {
  c.fn -= c.p->c_n * std::sqrt(6.0 * c.m_star * c.p->e_star * c.a) * v_n;
}

}  // namespace dpiflow::dem::effects
