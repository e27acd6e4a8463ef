// Time step from the Rayleigh and Hertz criteria (docs/physics-stage1.md section 4):
//   dt_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766)                       (Li, Xu & Thornton 2005)
//   t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5),  delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5),
//   F_max = (4/3) E* sqrt(R*) delta_max^(3/2)                                (Johnson 1985)
// Rule [choice]: dt = factor x dt_R of the smallest particle (factor 0.1), and at least 30 steps per t_c of
// the smallest contact pair at the largest expected relative speed.
#pragma once
#include <string>
#include <vector>

#include "stages/dem/system.hpp"

namespace dpiflow::dem {

double rayleigh_time(const Material& m, double radius);

struct HertzImpact {
  double contact_time, max_overlap, max_force;
};
HertzImpact hertz_impact(double e_star, double r_star, double m_star, double v);

struct TimeStep {
  double dt = 0;
  double dt_rayleigh = 0;  // of the smallest particle
  double t_contact = 0;    // shortest Hertz contact time over the particle classes and walls
  // the same at 1 m/s: t_c(v) = hertz_coefficient v^(-1/5) (the adaptive step, system.hpp, re-applies it)
  double hertz_coefficient = 0;
  std::string limited_by;  // "rayleigh" | "hertz" | "fixed"
  std::vector<std::string> warnings;
};

// Call after the particles, materials (finalised or not) and walls are in `s`.
// fixed_dt > 0: use it, and warn when it exceeds 0.3 dt_R or gives fewer than 30 steps per contact.
TimeStep choose_time_step(System& s, double v_rel_max, double factor = 0.1, double fixed_dt = 0,
                          double steps_per_contact = 30);

// The same rule re-applied after every step (system.hpp, AdaptiveStep): capped at factor x dt_R, at least
// steps_per_contact steps per Hertz contact at the speed of approach. Set it in System::options before
// init().
AdaptiveStep adaptive_step(const TimeStep& ts, double factor = 0.1, double steps_per_contact = 30);

}  // namespace dpiflow::dem
