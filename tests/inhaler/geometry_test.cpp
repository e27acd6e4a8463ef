// Aerolizer geometry: surfaces, regions, derived quantities, and the VTK rendering ParaView opens.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "stages/dem/geometry/aerolizer.hpp"
#include "stages/dem/geometry/aerolizer_vtk.hpp"
#include "stages/dem/geometry/capsule_wall.hpp"
#include "stages/dem/geometry/cylinder_wall.hpp"
#include "stages/dem/geometry/disk_wall.hpp"
#include "stages/dem/geometry/perforated_plate.hpp"

using namespace dpiflow::dem;
using Eigen::Vector3d;

TEST(AerolizerGeometry, InletAreaFlowRateAndSpinFollowTheSpec) {
  AerolizerParams p;
  EXPECT_NEAR(p.inlet_area(), 46e-6, 1e-9);  // 2 x 23 mm^2 [D]
  const double q = flow_rate_from_inlet_velocity(p, 40.0);
  EXPECT_NEAR(q * 60000, 110.4, 1e-9);  // 2.76 L/min per m/s
  EXPECT_NEAR(inlet_velocity_from_flow_rate(p, q), 40.0, 1e-12);
  EXPECT_NEAR(capsule_omega(q) * 60 / (2 * M_PI), 45 * 110.4, 1e-9);  // omega = 45 Q rpm
  EXPECT_EQ(p.validate(), "");
}

TEST(AerolizerGeometry, ValidateRejectsImpossibleDevices) {
  AerolizerParams p;
  p.capsule_length = 19e-3;
  EXPECT_NE(p.validate().find("capsule"), std::string::npos);
  p = AerolizerParams{};
  p.barrel_radius = 10e-3;
  EXPECT_NE(p.validate().find("barrel_radius"), std::string::npos);
  p = AerolizerParams{};
  p.grid_hole_diameter = 2e-3;
  EXPECT_NE(p.validate().find("grid_hole_diameter"), std::string::npos);
}

TEST(AerolizerGeometry, CylinderGapIsSignedInsideItsRange) {
  CylinderWall w(9e-3, 0, 8e-3, 1);
  WallContact c;
  ASSERT_TRUE(w.nearest(Vector3d(8e-3, 0, 4e-3), 50e-6, 1, 0, c));
  EXPECT_NEAR(c.gap, 1e-3 - 50e-6, 1e-15);
  EXPECT_NEAR(c.normal.x(), -1, 1e-15);
  ASSERT_TRUE(w.nearest(Vector3d(0, 9.2e-3, 4e-3), 50e-6, 1, 0, c));  // beyond the wall: negative
  EXPECT_LT(c.gap, 0);
  ASSERT_TRUE(w.nearest(Vector3d(9e-3, 0, 9e-3), 0.0, 1, 0, c));  // above the top rim: distance to the rim
  EXPECT_NEAR(c.gap, 1e-3, 1e-15);
  EXPECT_FALSE(w.nearest(Vector3d(0, 0, 4e-3), 50e-6, 1e-3, 0, c));  // farther than range
}

TEST(AerolizerGeometry, DiskFacesOneSideAndReportsItsRim) {
  DiskWall top(8e-3, 4.5e-3, 9e-3, -1, 2);
  WallContact c;
  ASSERT_TRUE(top.nearest(Vector3d(6e-3, 0, 7.5e-3), 50e-6, 1, 0, c));
  EXPECT_NEAR(c.gap, 0.5e-3 - 50e-6, 1e-15);
  EXPECT_NEAR(c.normal.z(), -1, 1e-15);
  ASSERT_TRUE(top.nearest(Vector3d(3.5e-3, 0, 7e-3), 0, 1, 0, c));  // under the opening: the inner rim
  EXPECT_NEAR(c.gap, std::sqrt(2.0) * 1e-3, 1e-12);
}

TEST(AerolizerGeometry, CapsuleSpinsAndMovesItsSurface) {
  const double omega = 500;
  CapsuleWall cap(15.9e-3, 2.85e-3, 4e-3, omega, 0.0, 4);
  const double t = 1e-3;  // axis turned by 0.5 rad
  const Vector3d tip = cap.tip(1, t);
  EXPECT_NEAR(tip.norm() > 0 ? std::atan2(tip.y(), tip.x()) : 0, 0.5, 1e-12);
  EXPECT_NEAR(std::hypot(tip.x(), tip.y()), 7.95e-3, 1e-12);
  WallContact c;
  const Vector3d probe = tip + 1e-4 * cap.axis(t);
  ASSERT_TRUE(cap.nearest(probe, 0, 1, t, c));
  EXPECT_NEAR(c.gap, 1e-4, 1e-12);
  EXPECT_NEAR(c.wall_velocity.norm(), omega * 7.95e-3, 1e-9);  // omega x r at the tip
  EXPECT_NEAR(c.wall_velocity.dot(cap.axis(t)), 0, 1e-12);
}

TEST(AerolizerGeometry, GridHasHolesFacesAndTheExpectedVoidage) {
  AerolizerParams p;
  Aerolizer dev(p, 0);
  const auto& g = dev.grid();
  EXPECT_TRUE(g.in_hole(0, 0));
  EXPECT_FALSE(g.in_hole(0.7e-3, 0.7e-3));  // between four holes
  const double nominal = M_PI * 1e-6 / (4 * 1.4e-3 * 1.4e-3);
  EXPECT_GT(g.voidage(), 0.6 * nominal);  // holes cut by the rim are solid
  EXPECT_LT(g.voidage(), nominal);
  WallContact c;
  ASSERT_TRUE(g.nearest(Vector3d(0.7e-3, 0.7e-3, 7.9e-3), 50e-6, 1, 0, c));  // below a bar: the face
  EXPECT_EQ(c.region, kGridFace);
  EXPECT_NEAR(c.gap, 0.1e-3 - 50e-6, 1e-15);
  ASSERT_TRUE(g.nearest(Vector3d(0.3e-3, 0, 8.5e-3), 50e-6, 1, 0, c));  // inside a hole: the hole wall
  EXPECT_EQ(c.region, kGridHole);
  EXPECT_NEAR(c.gap, 0.2e-3 - 50e-6, 1e-15);
}

TEST(AerolizerGeometry, RegionsNameTheInletSectors) {
  Aerolizer dev(AerolizerParams{}, 0);
  const double R = 9e-3;
  EXPECT_EQ(dev.refine_region(kSideWall, Vector3d(R * std::cos(0.2), R * std::sin(0.2), 1e-3)), kInletSector);
  EXPECT_EQ(dev.refine_region(kSideWall, Vector3d(R * std::cos(M_PI + 0.2), R * std::sin(M_PI + 0.2), 1e-3)),
            kInletSector);
  EXPECT_EQ(dev.refine_region(kSideWall, Vector3d(R * std::cos(1.5), R * std::sin(1.5), 1e-3)), kSideWall);
  EXPECT_EQ(dev.refine_region(kChamberTop, Vector3d(R * std::cos(0.2), R * std::sin(0.2), 8e-3)),
            kChamberTop);
  EXPECT_EQ(aerolizer_region_names().size(), static_cast<std::size_t>(kRegionCount));
  EXPECT_TRUE(dev.in_fluid(Vector3d(8e-3, 0, 1e-3), 0));
  EXPECT_FALSE(dev.in_fluid(Vector3d(0, 0, 4e-3), 0));      // inside the capsule
  EXPECT_FALSE(dev.in_fluid(Vector3d(6e-3, 0, 10e-3), 0));  // outside the bore
}

TEST(AerolizerGeometry, VtkFileParses) {
  Aerolizer dev(AerolizerParams{}, 0);
  const auto dir = std::filesystem::temp_directory_path() / "dpiflow_inhaler_vtk";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "aerolizer.vtk").string();
  const auto stats = write_aerolizer_vtk(dev, path, 0.0, 48);
  std::ifstream f(path);
  ASSERT_TRUE(f);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "# vtk DataFile Version 3.0");
  std::getline(f, line);  // title
  std::getline(f, line);
  EXPECT_EQ(line, "ASCII");
  std::getline(f, line);
  EXPECT_EQ(line, "DATASET POLYDATA");
  std::string kw, type;
  long np = 0;
  f >> kw >> np >> type;
  EXPECT_EQ(kw, "POINTS");
  EXPECT_EQ(np, stats.points);
  double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
  for (long i = 0; i < np; ++i)
    for (int a = 0; a < 3; ++a) {
      double v;
      ASSERT_TRUE(f >> v);
      ASSERT_TRUE(std::isfinite(v));
      lo[a] = std::min(lo[a], v);
      hi[a] = std::max(hi[a], v);
    }
  EXPECT_NEAR(hi[0], 9e-3, 1e-9);  // the chamber radius
  EXPECT_NEAR(lo[2], 0, 1e-12);
  EXPECT_NEAR(hi[2], 38e-3, 1e-9);  // the exit
  long npoly = 0, size = 0;
  f >> kw >> npoly >> size;
  EXPECT_EQ(kw, "POLYGONS");
  EXPECT_EQ(npoly, stats.polygons);
  long used = 0;
  for (long i = 0; i < npoly; ++i) {
    long n;
    ASSERT_TRUE(f >> n);
    EXPECT_TRUE(n == 3 || n == 4);
    used += n + 1;
    for (long k = 0; k < n; ++k) {
      long id;
      ASSERT_TRUE(f >> id);
      ASSERT_GE(id, 0);
      ASSERT_LT(id, np);
    }
  }
  EXPECT_EQ(used, size);
  long ncell = 0;
  f >> kw >> ncell;
  EXPECT_EQ(kw, "CELL_DATA");
  EXPECT_EQ(ncell, npoly);
  std::getline(f, line);
  std::getline(f, line);
  EXPECT_EQ(line, "SCALARS region int 1");
  std::getline(f, line);
  std::set<int> regions;
  for (long i = 0; i < ncell; ++i) {
    int r;
    ASSERT_TRUE(f >> r);
    regions.insert(r);
  }
  for (int r : {kChamberBase, kSideWall, kChamberTop, kInletSector, kCapsule, kGridFace, kGridHole, kBarrel})
    EXPECT_TRUE(regions.count(r)) << "region " << r << " missing from the rendering";
}
