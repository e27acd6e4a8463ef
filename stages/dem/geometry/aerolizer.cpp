#include "stages/dem/geometry/aerolizer.hpp"

#include <cmath>

#include "stages/dem/geometry/cylinder_wall.hpp"
#include "stages/dem/geometry/disk_wall.hpp"

namespace dpiflow::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

const std::vector<std::string>& aerolizer_region_names() {
  static const std::vector<std::string> names = {"chamber_base", "side_wall", "chamber_top",
                                                 "inlet",        "capsule",   "grid_face",
                                                 "grid_hole",    "barrel",    "exit"};
  return names;
}

std::string AerolizerParams::validate() const {
  auto pos = [](double v) { return std::isfinite(v) && v > 0; };
  if (!pos(chamber_radius) || !pos(chamber_height) || !pos(slot_height) || !pos(slot_length) ||
      !pos(capsule_length) || !pos(capsule_diameter) || !pos(grid_thickness) || !pos(grid_hole_diameter) ||
      !pos(grid_pitch) || !pos(barrel_radius) || !pos(barrel_length))
    return "every geometry dimension must be positive and finite";
  if (barrel_radius >= chamber_radius)
    return "geometry.barrel_radius must be smaller than geometry.chamber_radius";
  if (slot_height > chamber_height) return "geometry.slot_height exceeds geometry.chamber_height";
  if (slot_length > kPi * chamber_radius)
    return "geometry.slot_length exceeds half the chamber circumference";
  if (capsule_diameter > capsule_length) return "geometry.capsule_diameter exceeds geometry.capsule_length";
  if (0.5 * capsule_length >= chamber_radius)
    return "the capsule (geometry.capsule_length) does not fit in the chamber (geometry.chamber_radius)";
  if (capsule_height - 0.5 * capsule_diameter <= 0 ||
      capsule_height + 0.5 * capsule_diameter >= chamber_height)
    return "the capsule (geometry.capsule_height +- capsule_diameter/2) must lie inside the chamber height";
  if (grid_hole_diameter >= grid_pitch)
    return "geometry.grid_hole_diameter must be smaller than geometry.grid_pitch";
  if (grid_thickness >= barrel_length)
    return "geometry.grid_thickness must be smaller than geometry.barrel_length";
  return "";
}

double flow_rate_from_inlet_velocity(const AerolizerParams& g, double v) {
  return g.inlet_area() * v;
}
double inlet_velocity_from_flow_rate(const AerolizerParams& g, double q) {
  return q / g.inlet_area();
}
double capsule_omega(double q) {
  return 45.0 * (q * 60000.0) * 2.0 * kPi / 60.0;
}

Aerolizer::Aerolizer(const AerolizerParams& p, double omega) : p_(p) {
  const double Hc = p.chamber_height, Rc = p.chamber_radius, Rb = p.barrel_radius;
  surfaces_.push_back(std::make_unique<DiskWall>(0.0, 0.0, Rc, +1, kChamberBase));
  surfaces_.push_back(std::make_unique<CylinderWall>(Rc, 0.0, Hc, kSideWall));
  surfaces_.push_back(std::make_unique<DiskWall>(Hc, Rb, Rc, -1, kChamberTop));
  auto cap = std::make_unique<CapsuleWall>(p.capsule_length, 0.5 * p.capsule_diameter, p.capsule_height,
                                           omega, p.capsule_phase, kCapsule);
  capsule_ = cap.get();
  surfaces_.push_back(std::move(cap));
  auto grid = std::make_unique<PerforatedPlate>(Hc, p.grid_top(), Rb, p.grid_hole_diameter, p.grid_pitch,
                                                kGridFace, kGridHole);
  grid_ = grid.get();
  surfaces_.push_back(std::move(grid));
  surfaces_.push_back(std::make_unique<CylinderWall>(Rb, Hc, p.exit_z(), kBarrel));
}

int Aerolizer::refine_region(int region, const Eigen::Vector3d& x) const {
  if (region != kChamberBase && region != kSideWall) return region;
  if (std::sqrt(x.x() * x.x() + x.y() * x.y()) < 0.5 * p_.chamber_radius) return region;
  double th = std::atan2(x.y(), x.x());
  for (int i = 0; i < 2; ++i) {
    double d = std::fmod(th - slot_angle(i) + 4 * kPi, 2 * kPi);
    if (d <= p_.inlet_sector) return kInletSector;
  }
  return region;
}

bool Aerolizer::in_fluid(const Eigen::Vector3d& x, double t) const {
  const double rho = std::sqrt(x.x() * x.x() + x.y() * x.y());
  const double Hc = p_.chamber_height;
  bool inside = false;
  if (x.z() >= 0 && x.z() <= Hc)
    inside = rho <= p_.chamber_radius;
  else if (x.z() > Hc && x.z() <= p_.exit_z())
    inside = rho <= p_.barrel_radius;
  if (!inside) return false;
  if (x.z() >= Hc && x.z() <= p_.grid_top() && !grid_->in_hole(x.x(), x.y())) return false;
  WallContact c;
  if (capsule_->nearest(x, 0.0, 0.0, t, c) && c.gap < 0) return false;
  return true;
}

double Aerolizer::min_gap(const Eigen::Vector3d& c, double r, double t, int* which) const {
  double best = 1e300;
  WallContact wc;
  for (std::size_t i = 0; i < surfaces_.size(); ++i) {
    if (surfaces_[i]->nearest(c, r, 1e300, t, wc) && wc.gap < best) {
      best = wc.gap;
      if (which) *which = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace dpiflow::dem
