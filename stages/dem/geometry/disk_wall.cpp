#include "stages/dem/geometry/disk_wall.hpp"

#include <algorithm>
#include <cmath>

namespace dpiflow::dem {

bool DiskWall::nearest(const Eigen::Vector3d& c, double r, double range, double /*t*/,
                       WallContact& out) const {
  const double dz = side_ * (c.z() - z0_);
  if (std::abs(dz) - r > range) return false;
  const double rho = std::sqrt(c.x() * c.x() + c.y() * c.y());
  if (rho >= r_in_ && rho <= r_out_) {
    const double gap = dz - r;
    if (gap > range) return false;
    out.gap = gap;
    out.normal = Eigen::Vector3d(0, 0, side_);
    out.point = Eigen::Vector3d(c.x(), c.y(), z0_);
  } else {
    const Eigen::Vector3d e =
        rho > 1e-15 ? Eigen::Vector3d(c.x() / rho, c.y() / rho, 0) : Eigen::Vector3d::UnitX();
    const double rr = std::clamp(rho, r_in_, r_out_);
    const Eigen::Vector3d p(rr * e.x(), rr * e.y(), z0_);
    const Eigen::Vector3d d = c - p;
    const double dist = d.norm();
    const double gap = dist - r;
    if (gap > range) return false;
    out.gap = gap;
    out.normal = dist > 1e-15 ? Eigen::Vector3d(d / dist) : Eigen::Vector3d(0, 0, side_);
    out.point = p;
  }
  out.wall_velocity.setZero();
  out.region = region_;
  return true;
}

}  // namespace dpiflow::dem
