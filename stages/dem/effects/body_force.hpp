// A force that acts on each particle alone (gravity, fluid drag). Each one is its own loop over the
// particles, present only when the scene names it.
#pragma once
#include <memory>
#include <string>

#include "stages/dem/flow/flow_field.hpp"
#include "stages/dem/particles.hpp"

namespace dpiflow::dem {

class BodyForce {
 public:
  virtual ~BodyForce() = default;
  virtual void apply(Particles& p, double t) = 0;
  // Potential energy of the particles under this force (conservative forces only, else 0).
  virtual double potential(const Particles&) const { return 0; }
  virtual bool conservative() const { return false; }
  // Particles four (AVX2) or eight (AVX-512) at a time: System::init passes the width it chose (0 = none;
  // the same bits either way); a force without a lane form of that width ignores it.
  virtual void use_lanes(int /*width*/) {}
};

// What the body-force factories may read from the scene.
struct BodyForceOptions {
  Vec3 gravity = Vec3(0, 0, -9.81);       // m/s^2
  std::shared_ptr<const FlowField> flow;  // required by drag
  std::string drag_model = "di_felice";   // di_felice | schiller_naumann
  bool cunningham = false;                // Cunningham slip correction
  double mean_free_path = 0.068e-6;       // m, air at 20 C
};

}  // namespace dpiflow::dem
