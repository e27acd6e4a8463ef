#include "stages/dem/geometry/cylinder_wall.hpp"

#include <algorithm>
#include <cmath>

namespace dpiflow::dem {

bool CylinderWall::nearest(const Eigen::Vector3d& c, double r, double range, double /*t*/,
                           WallContact& out) const {
  const double rho = std::sqrt(c.x() * c.x() + c.y() * c.y());
  const Eigen::Vector3d e =
      rho > 1e-15 ? Eigen::Vector3d(c.x() / rho, c.y() / rho, 0) : Eigen::Vector3d::UnitX();
  if (c.z() >= z0_ && c.z() <= z1_) {
    const double gap = R_ - rho - r;
    if (gap > range) return false;
    out.gap = gap;
    out.normal = -e;
    out.point = Eigen::Vector3d(R_ * e.x(), R_ * e.y(), c.z());
  } else {
    const double zc = std::clamp(c.z(), z0_, z1_);
    const Eigen::Vector3d p(R_ * e.x(), R_ * e.y(), zc);
    const Eigen::Vector3d d = c - p;
    const double dist = d.norm();
    const double gap = dist - r;
    if (gap > range) return false;
    out.gap = gap;
    out.normal = dist > 1e-15 ? Eigen::Vector3d(d / dist) : Eigen::Vector3d(-e);
    out.point = p;
  }
  out.wall_velocity.setZero();
  out.region = region_;
  return true;
}

}  // namespace dpiflow::dem
