// The capsule: a spherocylinder (cylinder of radius a with hemispherical ends, total length L) lying across
// the chamber at height zc, its axis in the x-y plane, spinning about the device (z) axis at omega rad/s. The
// wall velocity at the contact point is omega x point, so a carrier hit by the capsule is batted.
#pragma once
#include "stages/dem/geometry/wall.hpp"

namespace dpiflow::dem {

class CapsuleWall : public WallSurface {
 public:
  CapsuleWall(double length, double radius, double zc, double omega, double phase, int region)
      : half_(0.5 * length - radius), a_(radius), zc_(zc), omega_(omega), phase_(phase), region_(region) {}
  bool nearest(const Eigen::Vector3d& c, double r, double range, double t, WallContact& out) const override;
  // Unit axis direction at time t.
  Eigen::Vector3d axis(double t) const;
  // Tip of end `end` (+1 or -1) at time t.
  Eigen::Vector3d tip(int end, double t) const;
  double omega() const { return omega_; }
  double radius() const { return a_; }
  double half_length() const { return half_ + a_; }
  double zc() const { return zc_; }
  double phase() const { return phase_; }

 private:
  double half_;  // half length of the cylindrical segment (centre line)
  double a_;
  double zc_, omega_, phase_;
  int region_;
};

}  // namespace dpiflow::dem
