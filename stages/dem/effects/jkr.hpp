// JKR adhesive elastic contact (Johnson, Kendall & Roberts 1971, Proc R Soc A 324:301), an alternative to
// hertz (+ vdw). w = work of adhesion (2 sqrt(gamma_i gamma_j)).
//   F = 4 E* a^3 / (3 R*) - sqrt(8 pi w E* a^3),   delta = a^2/R* - sqrt(2 pi w a / E*)
//   pull-off F_c = (3/2) pi w R*;  a_0^3 = 9 pi w R*^2 / (2 E*);  separation at a_f = a_0 / 6^(2/3),
//   delta_f = -a_0^2 / (2 6^(1/3) R*)   (displacement control)
// Hysteresis: contact forms at delta >= 0 and breaks at delta < delta_f. a(delta) is the largest root of
// f(s) = s^4 - R* c s - R* delta = 0 (s = sqrt(a), c = sqrt(2 pi w / E*)), convex and increasing for s > s_f,
// f'(s_f) = 0. Solved by Newton steps warm-started from the last steps' roots: on a convex increasing
// function a Newton step from below lands above the root and the iterates then fall monotonically onto it, so
// the solver cannot jump to the unstable branch or produce NaN at pull-off (the LAMMPS 2021 JKR wall does).
// The loop stops when the error left after the step, (f''/2f') ds^2 (quadratic convergence), is below 1e-13
// s: from the last step's root that is one or two steps, and no cbrt (only when a contact forms). In terms of
// s the force needs no root: a^3 = s^6, sqrt(8 pi w E* a^3) = sqrt(8 pi w E*) s^3. Friction and rolling scale
// with |F + 2 F_c| (the LAMMPS granular convention [choice]).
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

// sqrt of the contact radius for overlap delta (>= delta_f) on the stable branch s >= s_f; `s_guess` = last
// step's root or 0. rc = R* sqrt(2 pi w / E*), s_f = (rc/4)^(1/3) where f'(s_f) = 0.
inline double jkr_root(double rc, double s_f, double r_star, double delta, double s_guess) {
  const double rd = r_star * delta;
  double s = s_guess;
  if (!(s > s_f)) s = std::cbrt(rc) + root(root(r_star * std::max(delta, 0.0))) + 1e-300;
  for (int it = 0; it < 60; ++it) {
    const double s2 = s * s;
    const double fp = 4 * s2 * s - rc;
    if (fp <= 0) return s_f;
    const double ds = (s2 * s2 - rc * s - rd) / fp;
    s -= ds;
    if (s < s_f) return s_f;
    // error after this step ~ (f''/2f') ds^2 = 6 s^2 ds^2 / f'
    if (6 * s2 * ds * ds <= 1e-13 * s * fp) break;
  }
  return s;
}
inline double jkr_radius_s(double rc, double s_f, double r_star, double delta, double guess) {
  const double s = jkr_root(rc, s_f, r_star, delta, guess > 0 ? root(guess) : 0.0);
  return s * s;
}
inline double jkr_radius(double e_star, double r_star, double w, double delta, double guess) {
  const double rc = r_star * root(2 * std::numbers::pi * w / e_star);
  return jkr_radius_s(rc, std::cbrt(rc / 4), r_star, delta, guess);
}

inline double jkr_force(double e_star, double r_star, double w, double a) {
  const double a3 = a * a * a;
  return 4 * e_star * a3 / (3 * r_star) - root(8 * std::numbers::pi * w * e_star * a3);
}

// h.s > 0 marks an existing contact; h.xi is the Mindlin spring. s_f and delta_f follow from R* and the
// pair's c = sqrt(2 pi w / E*): delta_f = -(3/4) c s_f (where f(s_f) = 0).
[[gnu::always_inline]] inline void jkr(ContactState& c, ContactHistory& h) {
  const PairParams& p = *c.p;
  const double r = c.r_star;
  if (p.work <= 0) {  // no adhesion: plain Hertz
    if (c.delta <= 0) {
      h.s = 0;
      return;
    }
    c.touching = true;
    c.a = root(r * c.delta);
    c.sqrt_a = root(c.a);
    c.load = (4.0 / 3.0) * p.e_star * c.a * c.delta;
    c.fn += c.load;
    h.s = c.sqrt_a;
    return;
  }
  if (h.s <= 0 && c.delta < 0) return;  // not in contact; contact forms at delta >= 0
  const double rc = r * p.jkr_c;
  if (h.s <= 0 || h.jkr_sf <= 0) h.jkr_sf = std::cbrt(rc * 0.25);  // constant for the contact: cached
  const double s_f = h.jkr_sf;
  if (c.delta < -0.75 * p.jkr_c * s_f) {  // delta_f
    h.s = 0;
    h.s_prev = 0;
    h.s_prev2 = 0;
    h.jkr_sf = 0;
    return;
  }
  c.touching = true;
  // start from the quadratic extrapolation of the last three roots (the linear one of the last two while
  // there are only two): s moves smoothly during a contact, so that usually leaves one Newton step; any start
  // above s_f converges
  double guess = h.s;
  if (h.s_prev > 0) {
    const double e = h.s_prev2 > 0 ? 3 * (h.s - h.s_prev) + h.s_prev2 : 2 * h.s - h.s_prev;
    if (e > s_f) guess = e;
  }
  const double s = jkr_root(rc, s_f, r, c.delta, guess);
  h.s_prev2 = h.s_prev;
  h.s_prev = h.s;
  h.s = s;
  c.sqrt_a = s;
  c.a = s * s;
  const double s3 = c.a * s;
  const double f = (4.0 / 3.0) * p.e_star * s3 * s3 / r - p.jkr_k * s3;
  c.fn += f;
  c.load = std::abs(f + 3 * std::numbers::pi * p.work * r);  // |F + 2 F_c|
}

}  // namespace dpiflow::dem::effects
