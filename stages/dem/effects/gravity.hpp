// Gravity: F = m g on every free particle.
#pragma once
#include "stages/dem/effects/body_force.hpp"

namespace dpiflow::dem {

class Gravity : public BodyForce {
 public:
  explicit Gravity(const Vec3& g) : g_(g) {}
  void apply(Particles& p, double t) override;
  double potential(const Particles& p) const override;
  bool conservative() const override { return true; }
  void use_lanes(int width) override { wide_ = width == 8; }

 private:
  Vec3 g_;
  bool wide_ = false;  // eight particles at a time (AVX-512)
};

std::unique_ptr<BodyForce> make_gravity(const BodyForceOptions& o);

}  // namespace dpiflow::dem
