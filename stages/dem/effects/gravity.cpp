#include "stages/dem/effects/gravity.hpp"

namespace dpiflow::dem {

void Gravity::apply(Particles& p, double /*t*/) {
  const double g0 = g_.x(), g1 = g_.y(), g2 = g_.z();
  double* f = p.f.data()->data();
  const double* m = p.mass.data();
  const std::uint8_t* fixed = p.fixed.data();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (fixed[i]) continue;
    f[3 * i] += m[i] * g0;
    f[3 * i + 1] += m[i] * g1;
    f[3 * i + 2] += m[i] * g2;
  }
}

double Gravity::potential(const Particles& p) const {
  double u = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.fixed[i]) u -= p.mass[i] * g_.dot(p.x[i]);
  return u;
}

std::unique_ptr<BodyForce> make_gravity(const BodyForceOptions& o) {
  return std::make_unique<Gravity>(o.gravity);
}

}  // namespace dpiflow::dem
