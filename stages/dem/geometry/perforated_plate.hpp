// A perforated plate (the Aerolizer grid): the slab zb <= z <= zt inside rho <= R, pierced by round holes of
// diameter dh on a square lattice of pitch p (hole centres at (i p, j p)); holes that would cut the rim are
// left solid. Faces report region `face_region`, hole walls and hole rims `hole_region`. Two-sided: carriers
// may hit it from the chamber below or from the barrel above. Voidage = (number of holes) * dh^2 / (4 R^2)
// approximately pi dh^2 / (4 p^2).
#pragma once
#include "stages/dem/geometry/wall.hpp"

namespace dpiflow::dem {

class PerforatedPlate : public WallSurface {
 public:
  PerforatedPlate(double zb, double zt, double radius, double hole_diameter, double pitch, int face_region,
                  int hole_region)
      : zb_(zb),
        zt_(zt),
        R_(radius),
        a_(0.5 * hole_diameter),
        p_(pitch),
        face_(face_region),
        hole_(hole_region) {}
  bool nearest(const Eigen::Vector3d& c, double r, double range, double t, WallContact& out) const override;
  // Centre (x, y) of the hole nearest to (x, y); false if that lattice site is solid (cut by the rim).
  bool hole_centre(double x, double y, double& hx, double& hy) const;
  // True if (x, y) lies in an open hole.
  bool in_hole(double x, double y) const;
  // Open area / plate area.
  double voidage() const;
  int hole_count() const;
  double zb() const { return zb_; }
  double zt() const { return zt_; }
  double radius() const { return R_; }
  double hole_radius() const { return a_; }
  double pitch() const { return p_; }

 private:
  double zb_, zt_, R_, a_, p_;
  int face_, hole_;
};

}  // namespace dpiflow::dem
