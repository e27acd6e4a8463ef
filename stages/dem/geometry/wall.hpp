// A rigid wall surface a sphere can touch: planes in stage I; cylinders, disks, a perforated grid and a
// moving capsule in stage II. Each surface reports the nearest point to a sphere and the region it belongs
// to, so every collision can be logged with its region.
#pragma once
#include <string>

#include <Eigen/Core>

namespace dpiflow::dem {

struct WallContact {
  double gap = 0;                                     // surface-to-sphere-surface distance; < 0 = overlap
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, from the wall towards the sphere centre
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    // nearest point on the wall
  Eigen::Vector3d wall_velocity =
      Eigen::Vector3d::Zero();  // velocity of the wall at `point` (moving capsule)
  int region = 0;               // index into the geometry's region names
};

class WallSurface {
 public:
  virtual ~WallSurface() = default;
  // Nearest point of this surface to a sphere (centre c, radius r) at time t, if within `range` of the
  // sphere's surface (gap <= range). Returns false if farther away.
  virtual bool nearest(const Eigen::Vector3d& c, double r, double range, double t,
                       WallContact& out) const = 0;
};

}  // namespace dpiflow::dem
