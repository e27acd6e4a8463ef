// A parametric Aerolizer (docs/inhaler.md, physics-stage2.md section 1): a cylindrical swirl chamber (base at
// z = 0, top at z = Hc) with two diametrically opposite tangential inlet slots near the base, the capsule
// lying across the chamber and spinning about the device axis at omega = 45 Q rpm, a perforated grid plate on
// top of the chamber (z = Hc .. Hc + t_grid, radius = barrel radius), the barrel (bore of radius Rb up to the
// exit at z = Hc + barrel_length). The device axis is z, air leaves towards +z, the swirl turns in +theta.
// All lengths in metres. Values marked [E] are engineering estimates (see docs/inhaler.md).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "stages/dem/geometry/capsule_wall.hpp"
#include "stages/dem/geometry/perforated_plate.hpp"
#include "stages/dem/geometry/wall.hpp"

namespace dpiflow::dem {

enum AerolizerRegion : int {
  kChamberBase = 0,
  kSideWall = 1,
  kChamberTop = 2,
  kInletSector = 3,
  kCapsule = 4,
  kGridFace = 5,
  kGridHole = 6,
  kBarrel = 7,
  kExit = 8,
  kRegionCount = 9
};

// Region names, indexed by AerolizerRegion: chamber_base, side_wall, chamber_top, inlet, capsule, grid_face,
// grid_hole, barrel, exit.
const std::vector<std::string>& aerolizer_region_names();

struct AerolizerParams {
  double chamber_radius = 9.0e-3;        // [E] 17-20 mm diameter, OpenFOAM case 18 mm
  double chamber_height = 8.0e-3;        // [E] 7-10 mm
  double slot_height = 2.0e-3;           // [E] axial size of each inlet slot, at the base
  double slot_length = 11.5e-3;          // [E] slot size along the circumference; 2 x 11.5 mm^2 = 46 mm^2 [D]
  double capsule_length = 15.9e-3;       // [M] size 3 capsule
  double capsule_diameter = 5.7e-3;      // [M]
  double capsule_height = 4.0e-3;        // [E] axis height above the base (mid chamber)
  double capsule_phase = 0.0;            // capsule axis angle at t = 0, rad
  double grid_thickness = 1.0e-3;        // [E]
  double grid_hole_diameter = 1.0e-3;    // [E]
  double grid_pitch = 1.4e-3;            // [E] square pattern; voidage ~ pi dh^2 / 4 p^2 = 0.40
  double barrel_radius = 4.5e-3;         // [E] 8-10 mm bore
  double barrel_length = 30.0e-3;        // [E] from the chamber top (incl. the grid) to the exit
  double inlet_sector = 0.785398163397;  // [E] 45 deg of base and side wall downstream of each slot = "inlet"

  double slot_area() const { return slot_height * slot_length; }  // per slot, m^2
  double inlet_area() const { return 2.0 * slot_area(); }         // both slots
  double exit_z() const { return chamber_height + barrel_length; }
  double grid_top() const { return chamber_height + grid_thickness; }
  // Reason the parameters cannot form a device, or "" if they can.
  std::string validate() const;
};

// Q = 2 A_slot V (m^3/s) and the capsule spin omega = 45 Q[L/min] rpm, in rad/s.
double flow_rate_from_inlet_velocity(const AerolizerParams& g, double v);
double inlet_velocity_from_flow_rate(const AerolizerParams& g, double q);
double capsule_omega(double flow_rate_m3_s);

class Aerolizer {
 public:
  Aerolizer(const AerolizerParams& params, double capsule_omega_rad_s);
  const AerolizerParams& params() const { return p_; }
  const std::vector<std::unique_ptr<WallSurface>>& surfaces() const { return surfaces_; }
  const CapsuleWall& capsule() const { return *capsule_; }
  const PerforatedPlate& grid() const { return *grid_; }
  // Region of a contact, with base/side-wall hits inside the sector downstream of a slot relabelled
  // kInletSector.
  int refine_region(int region, const Eigen::Vector3d& point) const;
  // True if a point lies in the fluid volume (chamber or barrel, outside the capsule and the grid's solid) at
  // t.
  bool in_fluid(const Eigen::Vector3d& x, double t) const;
  // True once a centre has crossed the exit plane.
  bool exited(const Eigen::Vector3d& x) const { return x.z() >= p_.exit_z(); }
  // Azimuth of the leading edge of slot i (0 or 1): the jet enters tangentially there, turning in +theta.
  double slot_angle(int i) const { return i == 0 ? 0.0 : 3.14159265358979323846; }
  // Smallest signed gap of a sphere to any surface (for invariant checks); `which` gets the surface index.
  double min_gap(const Eigen::Vector3d& c, double r, double t, int* which = nullptr) const;

 private:
  AerolizerParams p_;
  std::vector<std::unique_ptr<WallSurface>> surfaces_;
  const CapsuleWall* capsule_ = nullptr;
  const PerforatedPlate* grid_ = nullptr;
};

}  // namespace dpiflow::dem
