#include "stages/dem/geometry/plane_wall.hpp"

namespace dpiflow::dem {

bool PlaneWall::nearest(const Eigen::Vector3d& c, double r, double range, double /*t*/,
                        WallContact& out) const {
  const double d = (c - p_).dot(n_);  // signed: < 0 means the centre is behind the wall
  const double gap = d - r;
  if (gap > range) return false;
  out.gap = gap;
  out.normal = n_;
  out.point = c - d * n_;
  out.wall_velocity.setZero();
  out.region = 0;
  return true;
}

}  // namespace dpiflow::dem
