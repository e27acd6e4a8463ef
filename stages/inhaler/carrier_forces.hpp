// Forces on a carrier in the air flow (one-way coupling), as the stage II integrator uses them.
//  drag:    F = m (u - v) / tau_p, tau_p = rho_p d^2 / (18 mu f(Re)), f = C_D Re / 24
//           Schiller & Naumann 1933: f = 1 + 0.15 Re^0.687 (Re < 1000), 0.44 Re / 24 above
//           Di Felice 1994 at porosity 1: C_D = (0.63 + 4.8 / sqrt(Re))^2
//  Saffman: F = 1.615 d^2 sqrt(rho_f mu / |w_f|) ((u - v) x w_f)     (Saffman 1965/1968, Re-uncorrected)
//  Magnus:  F = (pi/8) rho_f d^3 (Omega x (v - u)), Omega = w_p - w_f/2 (Rubinow & Keller 1961)
//  spin:    d w_p/dt = (w_f/2 - w_p) / tau_w, tau_w = rho_p d^2 / (60 mu)      (Stokes rotational drag)
#pragma once
#include <Eigen/Core>

#include "stages/inhaler/inhaler_config.hpp"

namespace dpiflow::inhaler {

// f(Re) = C_D Re / 24 (1 in the Stokes limit).
double drag_factor(DragLaw law, double re);
// Drag relaxation time (s) at slip speed `slip`.
double relaxation_time(DragLaw law, double d, double rho_p, double rho_f, double mu, double slip);
Eigen::Vector3d saffman_force(double d, double rho_f, double mu, const Eigen::Vector3d& slip,
                              const Eigen::Vector3d& vorticity);
Eigen::Vector3d magnus_force(double d, double rho_f, const Eigen::Vector3d& slip /*u - v*/,
                             const Eigen::Vector3d& omega_rel);

}  // namespace dpiflow::inhaler
