// The inside face of a finite cylinder about the z axis (chamber side wall, barrel bore). The fluid is inside
// (rho < R); the signed gap is R - rho - r within [z0, z1], so a sphere beyond the wall has a negative gap
// and cannot tunnel through it. Outside [z0, z1] the nearest point is the rim circle.
#pragma once
#include "stages/dem/geometry/wall.hpp"

namespace dpiflow::dem {

class CylinderWall : public WallSurface {
 public:
  CylinderWall(double radius, double z0, double z1, int region)
      : R_(radius), z0_(z0), z1_(z1), region_(region) {}
  bool nearest(const Eigen::Vector3d& c, double r, double range, double t, WallContact& out) const override;
  double radius() const { return R_; }
  double z0() const { return z0_; }
  double z1() const { return z1_; }
  int region() const { return region_; }

 private:
  double R_, z0_, z1_;
  int region_;
};

}  // namespace dpiflow::dem
