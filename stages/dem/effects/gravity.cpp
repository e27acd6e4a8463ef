#include "stages/dem/effects/gravity.hpp"

namespace dpiflow::dem {

void Gravity::apply(Particles& p, double /*t*/) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.fixed[i]) p.f[i] += p.mass[i] * g_;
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
