// `swirl`: the analytic Aerolizer flow field (docs/flow-fields.md; physics-stage2.md section 3, option (a)).
// Cylindrical coordinates about the device axis z, chamber base at z = 0. Every velocity is proportional to
// the inlet (slot) velocity V, k to V^2 and epsilon to V^3, so one field serves every flow rate.
//  - chamber swirl: Lamb-Oseen vortex u_theta = V K (1 - exp(-rho^2/rc^2))/rho, peak `peak_ratio` V at
//    rho = 1.121 rc, times tanh wall layers at the side wall, the base and the top;
//  - inlet jets: downstream of each slot an extra u_theta decaying with the angle, derived from an in-plane
//  stream
//    function so that it is divergence-free (it carries a small u_r);
//  - through-flow Q = 2 A_slot V, divergence-free by construction (Stokes stream function psi = Q F(z)/(2 pi)
//    outside the bore radius, Q F(z) rho^2/(2 pi Rb^2) inside it): u_r = -Q F'(z)/(2 pi rho) outside,
//    u_z = Q F(z)/(pi Rb^2) inside; F(z) = (1 - f) z/Hc + f (share of the end-wall layer under the top);
//  - a closed near-wall circulation (zero net flux, Stokes stream function): up the side wall, inwards under
//  the
//    chamber top, down through the core, out along the base; its strength `wall_through_flow` is the knob
//    that sets how fast carriers escape the wall (residence time);
//  - grid: flow through the holes only, at Q/(A_b voidage), swirl multiplied by `grid_residual_swirl`;
//  - barrel: an annular jet relaxing to a plug profile over `barrel_relax_length` (mean Q/A_b,
//  divergence-free),
//    residual swirl decaying over `barrel_swirl_decay`;
//  - turbulence: k = 1.5 (I V_ref)^2 per region, epsilon = C_mu^0.75 k^1.5 / l, both damped towards the walls
//    (k * W^2, epsilon * W^3, W = tanh(wall distance / turbulence_wall_layer)).
#pragma once
#include <string>
#include <vector>

#include "stages/dem/flow/flow_field.hpp"
#include "stages/dem/geometry/aerolizer.hpp"

namespace dpiflow::dem {

struct SwirlParams {
  double core_radius = 3.12e-3;    // Lamb-Oseen rc; peak at 1.121 rc = 3.5 mm [OF]
  double peak_ratio = 2.07;        // peak u_theta / V [OF: 2.02-2.07]
  double wall_layer = 0.3e-3;      // tanh wall-layer thickness at the side wall and the base [E]
  double top_layer = 0.5e-3;       // tanh layer under the chamber top and the grid [E]
  double jet_amplitude = 1.0;      // extra u_theta / V at the slot, near the wall [E]
  double jet_decay = 1.0;          // rad, e-folding angle of the jet downstream of the slot [E]
  double jet_rise = 0.1;           // rad, angle over which the jet builds up at the slot edge [E]
  double jet_width = 1.0e-3;       // radial width scale of the jet at the side wall [E]
  double wall_through_flow = 0.4;  // peak up-flow at the side wall / V (closed circulation) [calibrated]
  double wall_flow_exponent = 8;   // m: wall-layer sharpness of the circulation (thickness ~ Rc/m)
  // Fraction of the through-flow Q that reaches the exit through the boundary layer under the chamber top
  // (Ekman / Bodewadt end-wall layer of a confined vortex: the swirling core resists radial motion, so the
  // radial inflow concentrates in the end-wall layer) instead of uniformly over the height [E]; its radial
  // profile is s exp(-s), s = (Hc - z) / end_wall_layer (zero at the wall, peak one layer below it).
  double end_wall_through_flow = 0.5;   // [E] vortex-chamber studies: a large part of Q, here half
  double end_wall_layer = 0.25e-3;      // m [E] turbulent end-wall layer thickness scale (~top_layer / 2)
  double top_flow_exponent = 8;         // n: thickness of the inflow layer under the top ~ Hc/n
  double grid_residual_swirl = 0.05;    // swirl after the grid / swirl before it (standard grid) [E]
  double barrel_swirl_decay = 18e-3;    // m, e-folding length of the residual swirl in the barrel [E]
  double barrel_relax_length = 18e-3;   // m, annular jet -> plug relaxation length (~2 D_b) [OF]
  double barrel_profile_exponent = 12;  // N in the plug profile 1 - x^N and the jet x^2 (1 - x^N)
  double turbulence_intensity_chamber = 0.27;  // u'/V in the chamber [OF SST; RSM 2-3x lower]
  double turbulence_intensity_barrel = 0.14;   // u'/U in the barrel [OF]
  double turbulence_wall_layer = 0.5e-3;       // k -> 0 at walls: k * tanh(d_wall / this)^2 [E]
  double mixing_length_chamber = 1.26e-3;      // 0.07 x chamber diameter [E]
  double mixing_length_barrel = 0.63e-3;       // 0.07 x bore diameter [E]
  std::string validate() const;
};

class SwirlFlow : public FlowField {
 public:
  // inlet_velocity V (m/s) of each slot; capsule_omega (rad/s) only for masking the capsule volume.
  SwirlFlow(const AerolizerParams& geometry, const SwirlParams& params, double inlet_velocity,
            double capsule_omega);
  FlowSample at(const Eigen::Vector3d& x, double t) const override;
  double reference_velocity() const override { return V_; }
  double flow_rate() const { return Q_; }
  const SwirlParams& params() const { return s_; }
  const AerolizerParams& geometry() const { return g_; }
  // Pieces used by the tests: the chamber vortex alone and the axisymmetric (r, z) through-flow alone.
  double vortex_u_theta(double rho) const;

 private:
  void jet(double theta, double rho, double z, double& ut, double& ur) const;
  double jet_shape(double dphi, double* derivative) const;

  AerolizerParams g_;
  SwirlParams s_;
  double V_, Q_, omega_;
  // Cumulative through-flow fraction F(z) (F(0) = 0, F(Hc) = 1) and F'(z): uniform part plus end-wall layer.
  double through_F(double z, double* dF) const;
  double K_;            // vortex strength Gamma / (2 pi V), m
  double ew_norm_ = 1;  // normalisation of the end-wall profile over [0, Hc]
  double A_;            // circulation amplitude
  double jet_norm_;     // 1 / max of the angular jet shape
  double jet_c_;        // normalisation of the radial jet shape
  static constexpr int kJetTable = 4096;
  std::vector<double> jet_g_;  // tabulated angular jet shape (linear between nodes)
  double b_max_;
  double voidage_;
  PerforatedPlate grid_;
  CapsuleWall capsule_;
  double k_chamber_, eps_chamber_, k_barrel_, eps_barrel_;
};

}  // namespace dpiflow::dem
