// Hertz elastic normal force (Hertz 1882; Johnson 1985, Contact Mechanics, eq. 4.22), the Yu-group form:
//   F_cn = (4/3) E* sqrt(R*) delta^(3/2) n,  while delta > 0;  contact radius a = sqrt(R* delta).
#pragma once
#include <cmath>

#include "stages/dem/effects/contact_state.hpp"

namespace dpiflow::dem::effects {

inline void hertz(ContactState& c) {
  if (c.delta <= 0) return;
  c.touching = true;
  c.a = root(c.r_star * c.delta);
  c.sqrt_a = root(c.a);
  c.load = (4.0 / 3.0) * c.p->e_star * c.a * c.delta;
  c.fn += c.load;
}

// Elastic energy stored at overlap delta: (8/15) E* sqrt(R*) delta^(5/2).
inline double hertz_energy(double e_star, double r_star, double delta) {
  return delta > 0 ? (8.0 / 15.0) * e_star * std::sqrt(r_star) * std::pow(delta, 2.5) : 0.0;
}

}  // namespace dpiflow::dem::effects
