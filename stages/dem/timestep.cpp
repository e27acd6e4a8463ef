#include "stages/dem/timestep.hpp"

#include <cmath>
#include <numbers>
#include <set>
#include <sstream>
#include <tuple>

namespace dpiflow::dem {

double rayleigh_time(const Material& m, double radius) {
  return std::numbers::pi * radius * std::sqrt(m.density / m.shear_modulus()) / (0.1631 * m.poisson + 0.8766);
}

HertzImpact hertz_impact(double e_star, double r_star, double m_star, double v) {
  HertzImpact h{};
  h.contact_time = 2.868 * std::pow(m_star * m_star / (r_star * e_star * e_star * v), 0.2);
  h.max_overlap = std::pow(15 * m_star * v * v / (16 * e_star * std::sqrt(r_star)), 0.4);
  h.max_force = 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(h.max_overlap, 1.5);
  return h;
}

TimeStep choose_time_step(System& s, double v_rel_max, double factor, double fixed_dt,
                          double steps_per_contact) {
  s.materials.finalize();
  TimeStep ts;
  const auto& P = s.particles;
  // particle classes: (material, radius, mass)
  std::set<std::tuple<int, double, double>> classes;
  ts.dt_rayleigh = 1e300;
  for (std::size_t i = 0; i < P.size(); ++i) {
    classes.insert({P.material[i], P.radius[i], P.mass[i]});
    ts.dt_rayleigh = std::min(ts.dt_rayleigh, rayleigh_time(s.materials[P.material[i]], P.radius[i]));
  }
  const double v = std::max(v_rel_max, 1e-3);
  ts.t_contact = 1e300;
  for (auto a = classes.begin(); a != classes.end(); ++a) {
    const auto [ma, ra, mass_a] = *a;
    for (auto b = a; b != classes.end(); ++b) {
      const auto [mb, rb, mass_b] = *b;
      const auto& p = s.materials.pair(ma, mb);
      const auto h = hertz_impact(p.e_star, ra * rb / (ra + rb), mass_a * mass_b / (mass_a + mass_b), v);
      ts.t_contact = std::min(ts.t_contact, h.contact_time);
    }
    for (const auto& w : s.walls()) {
      const auto& p = s.materials.pair(ma, w.material);
      ts.t_contact = std::min(ts.t_contact, hertz_impact(p.e_star, ra, mass_a, v).contact_time);
    }
  }
  ts.hertz_coefficient = ts.t_contact * std::pow(v, 0.2);
  const double dt_r = factor * ts.dt_rayleigh;
  const double dt_h = ts.t_contact / steps_per_contact;
  auto sci = [](double x) {
    std::ostringstream o;
    o.precision(3);
    o << x;
    return o.str();
  };
  if (fixed_dt > 0) {
    ts.dt = fixed_dt;
    ts.limited_by = "fixed";
    if (fixed_dt > 0.3 * ts.dt_rayleigh)
      ts.warnings.push_back("fixed time step " + sci(fixed_dt) + " s exceeds 0.3 x the Rayleigh time " +
                            sci(ts.dt_rayleigh) + " s of the smallest particle: the run may be unstable");
    if (fixed_dt > dt_h)
      ts.warnings.push_back("fixed time step " + sci(fixed_dt) + " s gives " + sci(ts.t_contact / fixed_dt) +
                            " steps per Hertz contact (t_c = " + sci(ts.t_contact) + " s at " + sci(v) +
                            " m/s), fewer than " + sci(steps_per_contact) + ": contacts are under-resolved");
  } else if (dt_h < dt_r) {
    ts.dt = dt_h;
    ts.limited_by = "hertz";
  } else {
    ts.dt = dt_r;
    ts.limited_by = "rayleigh";
  }
  return ts;
}

AdaptiveStep adaptive_step(const TimeStep& ts, double factor, double steps_per_contact) {
  AdaptiveStep a;
  a.cap = factor * ts.dt_rayleigh;
  a.hertz_coefficient = ts.hertz_coefficient;
  a.steps_per_contact = steps_per_contact;
  return a;
}

}  // namespace dpiflow::dem
