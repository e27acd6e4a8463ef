// JKR: the characteristic points, a quasi-static pull-off that must end without NaN (LAMMPS 2021's JKR wall
// returns NaN there), and the sticking velocity bracketed (docs/physics-stage1.md section 2.1 and 6 (d)).
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "stages/dem/effects/jkr.hpp"
#include "tests/dem/scene_helpers.hpp"

namespace dpiflow::dem {
namespace {
using testing::add_floor;
using testing::material;

TEST(Jkr, CharacteristicPoints) {
  const double e = 1e8, r = 1e-6, w = 0.0305;
  const auto j = effects::jkr_points(e, r, w);
  EXPECT_NEAR(effects::jkr_force(e, r, w, j.a0), 0.0, 1e-12 * j.f_c);
  // delta(a0) > 0 and the solver finds a0 back from it
  const double d0 = j.a0 * j.a0 / r - std::sqrt(2 * std::numbers::pi * w * j.a0 / e);
  EXPECT_NEAR(effects::jkr_radius(e, r, w, d0, 0), j.a0, 1e-9 * j.a0);
  // at delta = 0 the force is -(8/9) F_c; at delta_f the radius is a_f and the force -(5/9) F_c
  EXPECT_NEAR(effects::jkr_force(e, r, w, effects::jkr_radius(e, r, w, 0, 0)), -8.0 / 9.0 * j.f_c,
              1e-8 * j.f_c);
  EXPECT_NEAR(effects::jkr_radius(e, r, w, j.delta_f, j.a0), j.a_f, 1e-6 * j.a_f);
  EXPECT_NEAR(effects::jkr_force(e, r, w, j.a_f), -5.0 / 9.0 * j.f_c, 1e-6 * j.f_c);
  // warm start from anywhere on the stable branch gives the same root
  EXPECT_NEAR(effects::jkr_radius(e, r, w, 0.3 * j.delta_f, 3 * j.a0),
              effects::jkr_radius(e, r, w, 0.3 * j.delta_f, 0), 1e-9 * j.a0);
}

// Pull on an adhered particle with a slowly rising force (force control): it lets go at F_c, and stays
// finite.
class Ramp : public BodyForce {
 public:
  Ramp(double rate) : rate_(rate) {}
  void apply(Particles& p, double t) override { p.f[0].z() += rate_ * t; }
  double rate_;
};

TEST(Jkr, QuasiStaticPullOffFromWallWithoutNan) {
  const double r = 1e-6, gamma = 0.01525, e = 1e8;
  System s;
  const int m = s.materials.add(material(e, 0.3, 1490, 0.3, 0.5, 0.5, 0, 0, gamma));
  s.materials.finalize();
  const auto& pp = s.materials.pair(m, m);
  const auto j = effects::jkr_points(pp.e_star, r, pp.work);
  const double d0 = j.a0 * j.a0 / r - std::sqrt(2 * std::numbers::pi * pp.work * j.a0 / pp.e_star);
  s.particles.add(Vec3(0, 0, r - d0), 2 * r, 1490, m);
  add_floor(s, m);
  s.set_effects({"jkr", "damping", "mindlin"});
  const double t_ramp = 40e-6;
  s.add_body_force(std::make_unique<Ramp>(1.5 * j.f_c / t_ramp));
  s.init(0.5e-9);
  // force control: the contact becomes unstable at F = -F_c, a_c = a_0 / 4^(1/3)
  const double a_c = j.a0 / std::cbrt(4.0);
  const double delta_c = a_c * a_c / r - std::sqrt(2 * std::numbers::pi * pp.work * a_c / pp.e_star);
  double f_detach = -1;
  s.run(static_cast<long>(t_ramp / 0.5e-9), [&](const System& sys) {
    EXPECT_TRUE(sys.particles.x[0].allFinite());
    if (r - sys.particles.x[0].z() < delta_c) {
      f_detach = 1.5 * j.f_c * sys.time() / t_ramp;
      return false;
    }
    return true;
  });
  ASSERT_GT(f_detach, 0) << "never detached";
  EXPECT_NEAR(f_detach, j.f_c, 0.02 * j.f_c);
  s.run(2000);  // flies off, still finite
  EXPECT_TRUE(s.particles.x[0].allFinite());
  EXPECT_GT(s.particles.v[0].z(), 0);
}

// Elastic JKR impact on a wall: v_s = 1.035 [F_c^5 / (m*^3 E*^2 R*)]^(1/6); 0.9 v_s sticks, 1.1 v_s rebounds.
bool sticks(double v_over_vs) {
  const double r = 1e-6, gamma = 0.01525;
  System s;
  const int m = s.materials.add(material(1e8, 0.3, 1490, 0.3, 0, 0, 0, 0, gamma));
  s.materials.finalize();
  const auto& pp = s.materials.pair(m, m);
  const double mass = 1490 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const auto j = effects::jkr_points(pp.e_star, r, pp.work);
  const double vs =
      1.035 * std::pow(std::pow(j.f_c, 5) / (mass * mass * mass * pp.e_star * pp.e_star * r), 1.0 / 6.0);
  s.particles.add(Vec3(0, 0, r + 1e-10), 2 * r, 1490, m, Vec3(0, 0, -v_over_vs * vs));
  add_floor(s, m);
  s.set_effects({"jkr"});
  s.init(0.1e-9);
  s.run(40000);  // 4 us: several contact times
  EXPECT_TRUE(s.particles.x[0].allFinite());
  return s.particles.x[0].z() - r < -j.delta_f;
}

TEST(Jkr, StickingVelocityBracketed) {
  EXPECT_TRUE(sticks(0.9));
  EXPECT_FALSE(sticks(1.1));
}

}  // namespace
}  // namespace dpiflow::dem
