// A flat annulus r_in <= rho <= r_out in the plane z = z0, facing +z (side = +1, chamber base) or -z (side =
// -1, chamber top). Within the annulus the gap is signed (a sphere behind the plane has a negative gap);
// outside it the nearest point is the nearer rim circle.
#pragma once
#include "stages/dem/geometry/wall.hpp"

namespace dpiflow::dem {

class DiskWall : public WallSurface {
 public:
  DiskWall(double z0, double r_in, double r_out, int side, int region)
      : z0_(z0), r_in_(r_in), r_out_(r_out), side_(side >= 0 ? 1 : -1), region_(region) {}
  bool nearest(const Eigen::Vector3d& c, double r, double range, double t, WallContact& out) const override;
  double z0() const { return z0_; }
  double r_in() const { return r_in_; }
  double r_out() const { return r_out_; }
  int side() const { return side_; }
  int region() const { return region_; }

 private:
  double z0_, r_in_, r_out_;
  int side_;
  int region_;
};

}  // namespace dpiflow::dem
