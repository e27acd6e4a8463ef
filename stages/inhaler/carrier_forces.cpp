#include "stages/inhaler/carrier_forces.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace dpiflow::inhaler {

double drag_factor(DragLaw law, double re) {
  if (re <= 1e-12) return law == DragLaw::DiFelice ? 0.96 : 1.0;
  if (law == DragLaw::SchillerNaumann) return re < 1000 ? 1.0 + 0.15 * std::pow(re, 0.687) : 0.44 * re / 24.0;
  const double cd = std::pow(0.63 + 4.8 / std::sqrt(re), 2);
  return cd * re / 24.0;
}

double relaxation_time(DragLaw law, double d, double rho_p, double rho_f, double mu, double slip) {
  const double re = rho_f * slip * d / mu;
  return rho_p * d * d / (18.0 * mu * drag_factor(law, re));
}

Eigen::Vector3d saffman_force(double d, double rho_f, double mu, const Eigen::Vector3d& slip,
                              const Eigen::Vector3d& w) {
  const double wn = w.norm();
  if (wn < 1e-12) return Eigen::Vector3d::Zero();
  return 1.615 * d * d * std::sqrt(rho_f * mu / wn) * slip.cross(w);
}

Eigen::Vector3d magnus_force(double d, double rho_f, const Eigen::Vector3d& slip, const Eigen::Vector3d& om) {
  return (3.14159265358979323846 / 8.0) * rho_f * d * d * d * om.cross(-slip);
}

}  // namespace dpiflow::inhaler
