#include "stages/dem/particles.hpp"

#include <cmath>
#include <numbers>

namespace dpiflow::dem {

std::size_t Particles::add(const Vec3& pos, double diameter, double density, int material_id, const Vec3& vel,
                           const Vec3& spin, bool is_fixed) {
  const double r = 0.5 * diameter;
  const double m = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double inertia_value = 0.4 * m * r * r;  // solid sphere
  x.push_back(pos);
  v.push_back(vel);
  w.push_back(spin);
  f.push_back(Vec3::Zero());
  t.push_back(Vec3::Zero());
  radius.push_back(r);
  mass.push_back(m);
  inv_mass.push_back(is_fixed ? 0.0 : 1.0 / m);
  inertia.push_back(inertia_value);
  inv_inertia.push_back(is_fixed ? 0.0 : 1.0 / inertia_value);
  material.push_back(material_id);
  fixed.push_back(is_fixed ? 1 : 0);
  return x.size() - 1;
}

double Particles::kinetic_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < size(); ++i)
    e += 0.5 * mass[i] * v[i].squaredNorm() + 0.5 * inertia[i] * w[i].squaredNorm();
  return e;
}

}  // namespace dpiflow::dem
