// A prescribed air flow: velocity (and k, epsilon where known) at a point. Stage I uses uniform and linear
// shear flows; stage II the analytic Aerolizer swirl or an imported CFD lattice. One-way coupling: particles
// feel the flow, the flow does not feel them.
#pragma once
#include <Eigen/Core>

namespace dpiflow::dem {

struct FlowSample {
  Eigen::Vector3d u = Eigen::Vector3d::Zero();  // m/s
  double k = 0;                                 // turbulent kinetic energy, m^2/s^2 (0 if unknown)
  double epsilon = 0;                           // dissipation rate, m^2/s^3 (0 if unknown)
  bool fluid = true;                            // false where the point is inside a solid / outside the field
};

class FlowField {
 public:
  virtual ~FlowField() = default;
  virtual FlowSample at(const Eigen::Vector3d& x, double t) const = 0;
  // The inlet/reference velocity the field was built for (fields are linear in it); 0 if not applicable.
  virtual double reference_velocity() const { return 0.0; }
  // Fluid properties (air at 20 C by default).
  double rho_f = 1.205;   // kg/m^3
  double mu_f = 1.81e-5;  // Pa s
};

}  // namespace dpiflow::dem
