// Van der Waals attraction from Hamaker constants (Hamaker 1937, Physica 4:1058; the Yu-group expression):
//   sphere-sphere: F = (H/6) 64 R1^3 R2^3 (h+R1+R2) / [(h^2+2R1 h+2R2 h)^2 (h^2+2R1 h+2R2 h+4R1 R2)^2]
//   sphere-plane : F = 2 H R^3 / (3 h^2 (h+2R)^2)       (the limit R2 -> inf)
// with h_eff = max(h, h_min) (so the force is constant, F(h_min), throughout overlap) and F = 0 for h >
// h_cut. Combining rule H_ij = sqrt(H_i H_j) (material.cpp). The force on i points towards j.
#pragma once
#include <cmath>

namespace dpiflow::dem::effects {

inline double vdw_sphere_sphere(double hamaker, double r1, double r2, double h) {
  const double s = h * h + 2 * r1 * h + 2 * r2 * h;
  const double t = s + 4 * r1 * r2;
  const double r13 = r1 * r1 * r1, r23 = r2 * r2 * r2;
  return hamaker / 6.0 * 64.0 * r13 * r23 * (h + r1 + r2) / (s * s * t * t);
}

inline double vdw_sphere_plane(double hamaker, double r, double h) {
  const double q = h + 2 * r;
  return 2.0 * hamaker * r * r * r / (3.0 * h * h * q * q);
}

// Potentials (U -> 0 at infinity), used by the energy guard and the energy test.
inline double vdw_potential_sphere_sphere(double hamaker, double r1, double r2, double h) {
  const double c = h + r1 + r2;  // centre distance
  const double c2 = c * c, sp = (r1 + r2) * (r1 + r2), sm = (r1 - r2) * (r1 - r2);
  return -hamaker / 6.0 *
         (2 * r1 * r2 / (c2 - sp) + 2 * r1 * r2 / (c2 - sm) + std::log((c2 - sp) / (c2 - sm)));
}
inline double vdw_potential_sphere_plane(double hamaker, double r, double h) {
  return -hamaker / 6.0 * (r / h + r / (h + 2 * r) + std::log(h / (h + 2 * r)));
}

}  // namespace dpiflow::dem::effects
