// Small scenes for the closed-form tests.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "stages/dem/geometry/plane_wall.hpp"
#include "stages/dem/system.hpp"

namespace dpiflow::dem::testing {

inline Material material(double e, double nu, double rho, double mu = 0.3, double cn = 0, double ct = 0,
                         double hamaker = 0, double rolling = 0, double gamma = 0) {
  Material m;
  m.name = "m";
  m.youngs = e;
  m.poisson = nu;
  m.density = rho;
  m.friction = mu;
  m.damping_n = cn;
  m.damping_t = ct;
  m.hamaker = hamaker;
  m.rolling = rolling;
  m.surface_energy = gamma;
  return m;
}

inline void add_floor(System& s, int mat) {
  s.add_wall(std::make_shared<PlaneWall>(Vec3::Zero(), Vec3::UnitZ()), mat, "floor");
}

// Runs until the contact log holds `n` records or `max_steps` pass.
inline void run_until_contacts(System& s, std::size_t n, long max_steps) {
  s.run(max_steps, [n](const System& sys) { return sys.contact_log().size() < n; });
}

}  // namespace dpiflow::dem::testing
