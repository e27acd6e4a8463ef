// JKR adhesive elastic contact (Johnson, Kendall & Roberts 1971, Proc R Soc A 324:301), an alternative to
// hertz (+ vdw). w = work of adhesion (2 sqrt(gamma_i gamma_j)).
//   F = 4 E* a^3 / (3 R*) - sqrt(8 pi w E* a^3),   delta = a^2/R* - sqrt(2 pi w a / E*)
//   pull-off F_c = (3/2) pi w R*;  a_0^3 = 9 pi w R*^2 / (2 E*);  separation at a_f = a_0 / 6^(2/3),
//   delta_f = -a_0^2 / (2 6^(1/3) R*)   (displacement control)
// Hysteresis: contact forms at delta >= 0 and breaks at delta < delta_f. a(delta) is the largest root of
// s^4 - R* c s - R* delta = 0 (s = sqrt(a), c = sqrt(2 pi w / E*)), found by Newton from above on this convex
// function: monotone, so it cannot jump to the unstable branch or produce NaN at pull-off (the LAMMPS 2021
// JKR wall does). Friction and rolling scale with |F + 2 F_c| (the LAMMPS granular convention [choice]).
#pragma once
#include <cmath>
#include <numbers>

#include "stages/dem/effects/contact_state.hpp"

namespace dpiflow::dem::effects {

struct JkrPoints {
  double f_c, a0, a_f, delta_f;
};
inline JkrPoints jkr_points(double e_star, double r_star, double w) {
  JkrPoints j{};
  j.f_c = 1.5 * std::numbers::pi * w * r_star;
  j.a0 = std::cbrt(9 * std::numbers::pi * w * r_star * r_star / (2 * e_star));
  j.a_f = j.a0 / std::pow(6.0, 2.0 / 3.0);
  j.delta_f = -j.a0 * j.a0 / (2 * std::cbrt(6.0) * r_star);
  return j;
}

// Contact radius for overlap delta (>= delta_f) on the stable branch s >= s_f; `guess` = last step's radius
// or 0. rc = R* sqrt(2 pi w / E*), s_f = (rc/4)^(1/3) where f'(s_f) = 0.
inline double jkr_radius_s(double rc, double s_f, double r_star, double delta, double guess) {
  auto f = [&](double s) { return s * s * s * s - rc * s - r_star * delta; };
  double s = guess > 0 ? std::sqrt(guess) : 0;
  if (s <= 0 || f(s) < 0) s = std::cbrt(rc) + std::sqrt(std::sqrt(r_star * std::max(delta, 0.0))) + 1e-300;
  for (int it = 0; it < 60; ++it) {
    const double fp = 4 * s * s * s - rc;
    if (fp <= 0) return s_f * s_f;
    const double ds = f(s) / fp;
    s -= ds;
    if (s < s_f) return s_f * s_f;
    if (std::abs(ds) <= 1e-12 * s) break;
  }
  return s * s;
}
inline double jkr_radius(double e_star, double r_star, double w, double delta, double guess) {
  const double rc = r_star * std::sqrt(2 * std::numbers::pi * w / e_star);
  return jkr_radius_s(rc, std::cbrt(rc / 4), r_star, delta, guess);
}

inline double jkr_force(double e_star, double r_star, double w, double a) {
  const double a3 = a * a * a;
  return 4 * e_star * a3 / (3 * r_star) - std::sqrt(8 * std::numbers::pi * w * e_star * a3);
}

// h.a > 0 marks an existing contact; h.xi is the Mindlin spring. s_f and delta_f follow from R* and the
// pair's c = sqrt(2 pi w / E*): delta_f = -(3/4) c s_f (where f(s_f) = 0).
inline void jkr(ContactState& c, ContactHistory& h) {
  const double w = c.p->work, e = c.p->e_star, r = c.r_star;
  if (w <= 0) {  // no adhesion: plain Hertz
    if (c.delta <= 0) {
      h.a = 0;
      return;
    }
    c.touching = true;
    c.a = std::sqrt(r * c.delta);
    c.load = (4.0 / 3.0) * e * c.a * c.delta;
    c.fn += c.load;
    h.a = c.a;
    return;
  }
  if (h.a <= 0 && c.delta < 0) return;  // not in contact; contact forms at delta >= 0
  const double rc = r * c.p->jkr_c;
  if (h.a <= 0 || h.jkr_sf <= 0) h.jkr_sf = std::cbrt(rc * 0.25);  // constant for the contact: cached
  const double s_f = h.jkr_sf;
  const double delta_f = -0.75 * c.p->jkr_c * s_f;
  if (c.delta < delta_f) {
    h.a = 0;
    h.jkr_sf = 0;
    return;
  }
  c.touching = true;
  c.a = jkr_radius_s(rc, s_f, r, c.delta, h.a);
  h.a = c.a;
  const double a3 = c.a * c.a * c.a;
  const double f = 4 * e * a3 / (3 * r) - std::sqrt(8 * std::numbers::pi * w * e * a3);
  c.fn += f;
  c.load = std::abs(f + 3 * std::numbers::pi * w * r);  // |F + 2 F_c|
}

}  // namespace dpiflow::dem::effects
