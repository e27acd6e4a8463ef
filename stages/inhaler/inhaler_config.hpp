// Everything one stage II run needs, in SI units, built from the stage's canonical params
// (inhaler_stage.cpp).
#pragma once
#include <cmath>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "stages/dem/flow/swirl.hpp"
#include "stages/dem/geometry/aerolizer.hpp"

namespace dpiflow::inhaler {

enum class DragLaw { SchillerNaumann, DiFelice };
enum class CollisionModel { Impulse, Soft };
enum class SizeDistribution { Mono, Uniform, LogNormal };

struct InhalerConfig {
  dem::AerolizerParams geometry;
  std::string flow_model = "swirl";  // swirl | lattice
  dem::SwirlParams swirl;
  std::string lattice_file;
  double lattice_reference_velocity = 40;
  double inlet_velocity = 40;  // m/s per slot; Q = 2 A_slot V

  // carriers
  SizeDistribution distribution = SizeDistribution::Mono;
  double diameter = 100e-6;     // mono size, uniform centre, log-normal median
  double diameter_min = 70e-6;  // uniform bounds, log-normal clip
  double diameter_max = 130e-6;
  double sigma_g = 1.2;  // log-normal geometric standard deviation
  double density = 1590;
  int count = 1000;

  // effects (forces); a disabled one is never evaluated
  bool drag = true;
  DragLaw drag_law = DragLaw::SchillerNaumann;
  bool gravity = true;
  Eigen::Vector3d g = Eigen::Vector3d(0, -9.81, 0);  // inhaler held horizontally, device axis along z
  bool saffman = false;
  bool magnus = false;
  bool turbulent_dispersion = true;

  // collisions
  CollisionModel collision_model = CollisionModel::Impulse;
  double restitution = 0.5;         // carrier-wall
  double friction = 0.3;            // carrier-wall Coulomb
  double rolling_friction = 0.002;  // carrier-wall rolling resistance (enduring contacts)
  // carrier-carrier [E, calibrated]: the effective restitution of a collision in the wall-pressed band at the
  // chamber-top corner (both carriers loaded against the wall by 100-1000 g, part of the energy going into
  // their wall contacts); 0.5 (a free binary impact) traps 1,000 carriers in that band (docs/inhaler.md)
  double carrier_restitution = 0.2;
  double carrier_friction = 0.3;
  double v_min = 0.5;  // m/s: slower approaches are enduring contacts, not impacts
  bool carrier_carrier = true;
  double youngs_modulus = 3.2e9;  // carrier (soft model)
  double poisson = 0.3;
  double wall_youngs_modulus = 2.4e9;  // device plastic (soft model)
  double wall_poisson = 0.37;

  // injection from both capsule ends, evenly over the capsule emptying time (paper: "at prescribed intervals
  // and velocities calculated from the spin speed of the capsule and empty time")
  double injection_duration = 0;  // s; 0: the emptying time capsule_revolutions / spin rate (emptying_time())
  // [E] revolutions the capsule turns while it empties: a fixed number of turns makes the emptying time fall
  // as 1/Q (Coates 2005: emptying time correlated with flow [S]); 70 turns give 0.85 s at 40 m/s (4968 rpm),
  // the end of the rise of the paper's collision counts (Fig. 8b), read as the end of the release
  double capsule_revolutions = 70;
  double injection_radial_velocity = 0.5;  // m/s outward along the capsule axis, on top of omega x r

  // stepping and bookkeeping
  double end_time = 2.0;
  double sync_step = 1e-4;     // s, carrier-carrier collisions are searched once per sync step
  double max_travel = 0.5e-3;  // m per free-flight step
  double merge_time = 1e-3;    // s, a contact that resumes within this time continues the same record
  double series_bin = 0.01;    // s, time-series bin width
  std::uint64_t seed = 1;
};

// The time over which the capsule releases its carriers: injection_duration if given (> 0), else
// capsule_revolutions turns at the spin rate omega = 45 Q rpm.
inline double emptying_time(const InhalerConfig& c) {
  if (c.injection_duration > 0) return c.injection_duration;
  const double omega = dem::capsule_omega(dem::flow_rate_from_inlet_velocity(c.geometry, c.inlet_velocity));
  return omega != 0 ? c.capsule_revolutions * 2 * 3.14159265358979323846 / std::abs(omega) : 0.0;
}

}  // namespace dpiflow::inhaler
