// Hertz elastic impact against the closed forms of Johnson (1985): contact time, peak overlap, peak force,
// rebound speed (docs/physics-stage1.md section 4 and 6).
#include <gtest/gtest.h>

#include "stages/dem/timestep.hpp"
#include "tests/dem/scene_helpers.hpp"

namespace dpiflow::dem {
namespace {
using testing::add_floor;
using testing::material;

TEST(Hertz, SpherePlaneContactTimePeakOverlapAndForce) {
  System s;
  const int m = s.materials.add(material(1e8, 0.3, 1490));
  const int w = s.materials.add(material(2.5e9, 0.35, 1000));
  const double r = 1e-6, v = 2.0;
  s.particles.add(Vec3(0, 0, r + 1e-9), 2 * r, 1490, m, Vec3(0, 0, -v));
  add_floor(s, w);
  s.set_effects({"hertz"});
  s.enable_contact_log(true);
  s.materials.finalize();
  const auto& p = s.materials.pair(m, w);
  const auto ref = hertz_impact(p.e_star, r, s.particles.mass[0], v);
  s.init(ref.contact_time / 2000);
  testing::run_until_contacts(s, 1, 10000);
  ASSERT_EQ(s.contact_log().size(), 1u);
  const auto& c = s.contact_log()[0];
  EXPECT_NEAR(c.t_end - c.t_start, ref.contact_time, 0.01 * ref.contact_time);
  EXPECT_NEAR(c.peak_overlap, ref.max_overlap, 0.01 * ref.max_overlap);
  EXPECT_NEAR(c.peak_force, ref.max_force, 0.01 * ref.max_force);
  EXPECT_NEAR(s.particles.v[0].z(), v, 1e-3 * v);  // elastic: rebound speed = impact speed
}

// Two spheres of unlike size, both in the neighbour list (ratio 3) or the larger handled apart (ratio 10).
void sphere_sphere(double r2) {
  System s;
  const int m = s.materials.add(material(3.45e9, 0.3, 1490));
  const double r1 = 1e-6, v = 1.0;
  s.particles.add(Vec3(0, 0, 0), 2 * r1, 1490, m, Vec3(0.5 * v, 0, 0));
  s.particles.add(Vec3(r1 + r2 + 1e-9, 0, 0), 2 * r2, 1490, m, Vec3(-0.5 * v, 0, 0));
  s.set_effects({"hertz"});
  s.enable_contact_log(true);
  s.materials.finalize();
  const auto& pp = s.particles;
  const double mstar = pp.mass[0] * pp.mass[1] / (pp.mass[0] + pp.mass[1]);
  const auto ref = hertz_impact(s.materials.pair(m, m).e_star, r1 * r2 / (r1 + r2), mstar, v);
  s.init(ref.contact_time / 2000);
  EXPECT_EQ(s.large_bodies().size(), r2 > 4 * r1 ? 1u : 0u);
  testing::run_until_contacts(s, 1, 10000);
  ASSERT_EQ(s.contact_log().size(), 1u);
  const auto& c = s.contact_log()[0];
  EXPECT_NEAR(c.t_end - c.t_start, ref.contact_time, 0.01 * ref.contact_time);
  EXPECT_NEAR(c.peak_overlap, ref.max_overlap, 0.01 * ref.max_overlap);
  EXPECT_NEAR(c.peak_force, ref.max_force, 0.01 * ref.max_force);
  // momentum conserved, relative speed restored
  const Vec3 mom = pp.mass[0] * pp.v[0] + pp.mass[1] * pp.v[1];
  EXPECT_NEAR(mom.x(), 0.5 * v * (pp.mass[0] - pp.mass[1]), 1e-9 * v * pp.mass[1]);
  EXPECT_NEAR((pp.v[1] - pp.v[0]).x(), v, 1e-3 * v);
}

TEST(Hertz, SphereSphereInList) {
  sphere_sphere(3e-6);
}
TEST(Hertz, SphereSphereLargeBodyApart) {
  sphere_sphere(10e-6);
}

TEST(TimeStep, RayleighMatchesSpecTable) {
  // docs/physics-stage1.md section 4: 2 um mannitol (rho 1490, nu 0.3): 3.60 ns at 3.45 GPa, 21.1 ns at 1e8
  // Pa
  Material m = material(3.45e9, 0.3, 1490);
  EXPECT_NEAR(rayleigh_time(m, 1e-6), 3.60e-9, 0.01e-9);
  m.youngs = 1e8;
  EXPECT_NEAR(rayleigh_time(m, 1e-6), 21.1e-9, 0.1e-9);
}

TEST(TimeStep, FixedStepTooLargeWarns) {
  System s;
  const int m = s.materials.add(material(1e8, 0.3, 1490));
  s.particles.add(Vec3(0, 0, 0), 2e-6, 1490, m);
  s.particles.add(Vec3(3e-6, 0, 0), 2e-6, 1490, m);
  const auto derived = choose_time_step(s, 1.0);
  EXPECT_TRUE(derived.warnings.empty());
  EXPECT_LE(derived.dt, 0.1 * derived.dt_rayleigh * (1 + 1e-12));
  const auto fixed = choose_time_step(s, 1.0, 0.1, 10 * derived.dt_rayleigh);
  EXPECT_EQ(fixed.limited_by, "fixed");
  ASSERT_FALSE(fixed.warnings.empty());
  EXPECT_NE(fixed.warnings[0].find("unstable"), std::string::npos);
}

}  // namespace
}  // namespace dpiflow::dem
