// An infinite rigid plane through `point` with unit normal `normal` (the side the particles live on).
#pragma once
#include "stages/dem/geometry/wall.hpp"

namespace dpiflow::dem {

class PlaneWall : public WallSurface {
 public:
  PlaneWall(const Eigen::Vector3d& point, const Eigen::Vector3d& normal)
      : p_(point), n_(normal.normalized()) {}
  bool nearest(const Eigen::Vector3d& c, double r, double range, double t, WallContact& out) const override;
  const Eigen::Vector3d& normal() const { return n_; }
  const Eigen::Vector3d& point() const { return p_; }

 private:
  Eigen::Vector3d p_, n_;
};

}  // namespace dpiflow::dem
