#include "stages/dem/geometry/perforated_plate.hpp"

#include <algorithm>
#include <cmath>

namespace dpiflow::dem {

bool PerforatedPlate::hole_centre(double x, double y, double& hx, double& hy) const {
  hx = std::round(x / p_) * p_;
  hy = std::round(y / p_) * p_;
  return std::sqrt(hx * hx + hy * hy) + a_ <= R_ - 1e-9;
}

bool PerforatedPlate::in_hole(double x, double y) const {
  double hx, hy;
  if (!hole_centre(x, y, hx, hy)) return false;
  return std::sqrt((x - hx) * (x - hx) + (y - hy) * (y - hy)) < a_;
}

int PerforatedPlate::hole_count() const {
  const int n = static_cast<int>(std::ceil(R_ / p_)) + 1;
  int count = 0;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      if (std::sqrt(double(i * i + j * j)) * p_ + a_ <= R_ - 1e-9) ++count;
  return count;
}

double PerforatedPlate::voidage() const {
  return hole_count() * a_ * a_ / (R_ * R_);
}

bool PerforatedPlate::nearest(const Eigen::Vector3d& c, double r, double range, double /*t*/,
                              WallContact& out) const {
  const double zmid = 0.5 * (zb_ + zt_), half = 0.5 * (zt_ - zb_);
  if (std::abs(c.z() - zmid) - half - r > range) return false;
  if (std::sqrt(c.x() * c.x() + c.y() * c.y()) > R_)
    return false;  // the bore wall and the chamber top take over there
  double hx, hy;
  const bool open = hole_centre(c.x(), c.y(), hx, hy);
  const Eigen::Vector2d d(c.x() - hx, c.y() - hy);
  const double rl = d.norm();
  const bool inside_hole = open && rl < a_;
  const Eigen::Vector2d e = rl > 1e-15 ? Eigen::Vector2d(d / rl) : Eigen::Vector2d(1, 0);
  out.wall_velocity.setZero();
  if (c.z() >= zb_ && c.z() <= zt_) {
    if (inside_hole) {  // hole wall, horizontal normal towards the hole axis
      out.gap = a_ - rl - r;
      out.normal = Eigen::Vector3d(-e.x(), -e.y(), 0);
      out.point = Eigen::Vector3d(hx + a_ * e.x(), hy + a_ * e.y(), c.z());
      out.region = hole_;
    } else {  // centre inside the solid (should not happen): push out through the nearest face
      const double to_top = zt_ - c.z(), to_bottom = c.z() - zb_;
      const double to_hole = open ? rl - a_ : 1e300;
      if (to_hole < std::min(to_top, to_bottom)) {
        out.gap = -to_hole - r;
        out.normal = Eigen::Vector3d(-e.x(), -e.y(), 0);
        out.point = Eigen::Vector3d(hx + a_ * e.x(), hy + a_ * e.y(), c.z());
        out.region = hole_;
      } else if (to_top < to_bottom) {
        out.gap = -to_top - r;
        out.normal = Eigen::Vector3d::UnitZ();
        out.point = Eigen::Vector3d(c.x(), c.y(), zt_);
        out.region = face_;
      } else {
        out.gap = -to_bottom - r;
        out.normal = -Eigen::Vector3d::UnitZ();
        out.point = Eigen::Vector3d(c.x(), c.y(), zb_);
        out.region = face_;
      }
    }
  } else {
    const bool below = c.z() < zb_;
    const double zf = below ? zb_ : zt_;
    if (!inside_hole) {  // face directly below/above
      out.gap = std::abs(c.z() - zf) - r;
      out.normal = Eigen::Vector3d(0, 0, below ? -1.0 : 1.0);
      out.point = Eigen::Vector3d(c.x(), c.y(), zf);
      out.region = face_;
    } else {  // over a hole: nearest solid point is the hole's rim
      const Eigen::Vector3d p(hx + a_ * e.x(), hy + a_ * e.y(), zf);
      const Eigen::Vector3d dv = c - p;
      const double dist = dv.norm();
      out.gap = dist - r;
      out.normal = dist > 1e-15 ? Eigen::Vector3d(dv / dist) : Eigen::Vector3d(0, 0, below ? -1.0 : 1.0);
      out.point = p;
      out.region = hole_;
    }
  }
  return out.gap <= range;
}

}  // namespace dpiflow::dem
