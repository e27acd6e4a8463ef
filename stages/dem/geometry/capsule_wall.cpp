#include "stages/dem/geometry/capsule_wall.hpp"

#include <algorithm>
#include <cmath>

namespace dpiflow::dem {

Eigen::Vector3d CapsuleWall::axis(double t) const {
  const double a = phase_ + omega_ * t;
  return {std::cos(a), std::sin(a), 0.0};
}

Eigen::Vector3d CapsuleWall::tip(int end, double t) const {
  return Eigen::Vector3d(0, 0, zc_) + (end >= 0 ? 1.0 : -1.0) * (half_ + a_) * axis(t);
}

bool CapsuleWall::nearest(const Eigen::Vector3d& c, double r, double range, double t,
                          WallContact& out) const {
  // Quick reject on the bounding cylinder about z.
  if (std::abs(c.z() - zc_) - a_ - r > range) return false;
  const Eigen::Vector3d ctr(0, 0, zc_);
  const Eigen::Vector3d ax = axis(t);
  const double s = std::clamp((c - ctr).dot(ax), -half_, half_);
  const Eigen::Vector3d q = ctr + s * ax;
  const Eigen::Vector3d d = c - q;
  const double dist = d.norm();
  const double gap = dist - a_ - r;
  if (gap > range) return false;
  out.gap = gap;
  out.normal = dist > 1e-15 ? Eigen::Vector3d(d / dist) : Eigen::Vector3d::UnitZ();
  out.point = q + a_ * out.normal;
  out.wall_velocity = Eigen::Vector3d(-omega_ * out.point.y(), omega_ * out.point.x(), 0.0);
  out.region = region_;
  return true;
}

}  // namespace dpiflow::dem
