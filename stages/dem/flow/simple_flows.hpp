// Stage I flows: a uniform stream and a linear near-wall shear layer, both parallel to a wall.
#pragma once
#include <algorithm>

#include "stages/dem/flow/flow_field.hpp"

namespace dpiflow::dem {

// u = U everywhere.
class UniformFlow : public FlowField {
 public:
  explicit UniformFlow(const Eigen::Vector3d& u) : u_(u) {}
  FlowSample at(const Eigen::Vector3d& x, double t) const override;
  double reference_velocity() const override { return u_.norm(); }
  const Eigen::Vector3d& velocity() const { return u_; }  // non-virtual, for the drag loop

 private:
  Eigen::Vector3d u_;
};

// Linear shear layer over a wall through `origin` with unit normal `normal`: u = U min(y / thickness, 1)
// along the wall, y = distance from the wall (u = 0 below it).
class LinearShearFlow : public FlowField {
 public:
  LinearShearFlow(const Eigen::Vector3d& u_outer, const Eigen::Vector3d& origin,
                  const Eigen::Vector3d& normal, double thickness)
      : u_(u_outer), o_(origin), n_(normal.normalized()), delta_(thickness) {}
  FlowSample at(const Eigen::Vector3d& x, double t) const override;
  double reference_velocity() const override { return u_.norm(); }
  double shear_rate() const { return u_.norm() / delta_; }
  // Non-virtual, for the drag loop: at(x).u = u_outer() * profile(x), x as 3 packed doubles.
  const Eigen::Vector3d& u_outer() const { return u_; }
  const Eigen::Vector3d& origin() const { return o_; }
  const Eigen::Vector3d& normal() const { return n_; }
  double thickness() const { return delta_; }
  double profile(const double* x) const {
    const double y = (x[0] - o_.x()) * n_.x() + (x[1] - o_.y()) * n_.y() + (x[2] - o_.z()) * n_.z();
    return std::clamp(y / delta_, 0.0, 1.0);
  }

 private:
  Eigen::Vector3d u_, o_, n_;
  double delta_;
};

}  // namespace dpiflow::dem
