// The pinch rule (stages/dem/system.hpp, SystemOptions::pinch_overlap): a drug pressed by a carrier against a
// wall beyond a set overlap is embedded in the wall. Smallest scene: one 20 um carrier, one 2 um drug under
// it.
#include <memory>

#include <gtest/gtest.h>

#include "engine/core/stage.hpp"
#include "stages/dem/analysis/classify.hpp"
#include "stages/dem/geometry/plane_wall.hpp"
#include "stages/dem/system.hpp"

namespace dpiflow::dem {
namespace {

Material soft(double rho) {
  Material m;
  m.name = "soft";
  m.youngs = 1e8;  // the reduced profile
  m.poisson = 0.3;
  m.density = rho;
  m.damping_n = 0.3;
  m.damping_t = 0.3;
  m.hamaker = 1.2e-19;
  return m;
}

// carrier (index 0) moving down at v onto drug (index 1, moving down at vd) above the wall z = 0
void scene(System& s, double v, double vd, double drug_z) {
  const double dx = 0;
  const int mc = s.materials.add(soft(1590));
  const int md = s.materials.add(soft(1490));
  const int mw = s.materials.add(soft(1000));
  const double rc = 10e-6, rd = 1e-6;
  const Vec3 xd(dx, 0, drug_z);
  // carrier touching the drug
  const Vec3 dir = Vec3(-dx, 0, std::sqrt(std::max(0.0, (rc + rd) * (rc + rd) - dx * dx))).normalized();
  s.particles.add(xd + (rc + rd) * dir, 2 * rc, 1590, mc, Vec3(0, 0, -v));
  s.particles.add(xd, 2 * rd, 1490, md, Vec3(0, 0, -vd));
  s.add_wall(std::make_shared<PlaneWall>(Vec3::Zero(), Vec3::UnitZ()), mw, "wall");
  s.set_effects({"hertz", "damping", "vdw"});
  s.init(2e-9);
}

TEST(Pinch, DrugUnderCarrierIsEmbeddedNeverBehindTheWall) {
  System s;
  scene(s, 15, 15, 1.01e-6);
  double lowest = 1;
  s.run(20000, [&](const System& sys) {
    lowest = std::min(lowest, sys.particles.x[1].z());
    return true;
  });
  EXPECT_TRUE(s.embedded(1));
  EXPECT_FALSE(s.embedded(0));
  EXPECT_EQ(s.embedded_count(), 1);
  EXPECT_GT(lowest, 0.5e-6) << "the drug centre went deeper than half its radius into the wall";
  // the carrier hit the wall itself and rebounded
  EXPECT_GT(s.particles.v[0].z(), 0);
  EXPECT_TRUE(s.particles.v[1].isZero());
  // an embedded drug is deposited, not residue, although the carrier sits on it
  Classifier cl(0, {1}, 0.4e-9, 1e-9);
  EXPECT_EQ(cl.classify(s).cls[0], DrugClass::Deposited);
}

TEST(Pinch, RuleOffStopsWithDiagnostic) {
  System s;
  s.options.pinch_overlap = 0;
  EXPECT_THROW(
      {
        scene(s, 15, 15, 1.01e-6);
        s.run(20000);
      },
      StageError);
}

TEST(Pinch, SlowTouchEmbedsNothing) {
  // at 0.05 m/s the contact stays far below the pinch overlap: the drug is not embedded
  System s;
  scene(s, 0.05, 0.05, 1.01e-6);
  s.run(20000);
  EXPECT_EQ(s.embedded_count(), 0);
}

TEST(Pinch, UnbackedDrugIsNeverEmbedded) {
  // the carrier hits a resting drug at 5 m/s far from the wall: the overlap exceeds the pinch overlap (about
  // 0.24 of the drug radius by the Hertz closed form) but nothing backs the drug, so it is pushed, not
  // embedded
  System s;
  scene(s, 5, 0, 2e-3);
  s.run(2000);
  EXPECT_EQ(s.embedded_count(), 0);
}

}  // namespace
}  // namespace dpiflow::dem
