// Tangential contact: oblique impact in gross sliding, sliding block, rolling deceleration
// (docs/physics-stage1.md section 6).
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "stages/dem/timestep.hpp"
#include "tests/dem/scene_helpers.hpp"

namespace dpiflow::dem {
namespace {
using testing::add_floor;
using testing::material;

// Elastic (e = 1) oblique impact, Coulomb sliding throughout: e_t = 1 - mu (1 + e) / tan(alpha),
// w' = (5/2) mu (1 + e) v cos(alpha) / R, alpha from the normal (valid while tan(alpha) > (7/2) mu (1 + e)).
TEST(Mindlin, ObliqueImpactGrossSliding) {
  const double mu = 0.2, v = 1.0, alpha = 60 * std::numbers::pi / 180, r = 1e-6, e = 1.0;
  System s;
  const int m = s.materials.add(material(1e8, 0.3, 1490, mu));
  s.particles.add(Vec3(0, 0, r + 1e-10), 2 * r, 1490, m, Vec3(v * std::sin(alpha), 0, -v * std::cos(alpha)));
  add_floor(s, m);
  s.set_effects({"hertz", "mindlin"});
  s.enable_contact_log(true);
  s.materials.finalize();
  const auto ref = hertz_impact(s.materials.pair(m, m).e_star, r, s.particles.mass[0], v * std::cos(alpha));
  s.init(ref.contact_time / 3000);
  testing::run_until_contacts(s, 1, 20000);
  ASSERT_EQ(s.contact_log().size(), 1u);
  const double et = s.particles.v[0].x() / (v * std::sin(alpha));
  const double et_ref = 1 - mu * (1 + e) / std::tan(alpha);
  EXPECT_NEAR(et, et_ref, 0.01 * et_ref);
  const double w_ref = 2.5 * mu * (1 + e) * v * std::cos(alpha) / r;
  EXPECT_NEAR(s.particles.w[0].y(), w_ref, 0.02 * w_ref);  // +y spin for motion along +x on a floor below
  EXPECT_NEAR(s.particles.v[0].z(), v * std::cos(alpha), 2e-3 * v);
}

// A sphere that cannot rotate (a block) slides on a floor under gravity: deceleration mu_s g, so F_t = mu_s
// F_n.
TEST(Mindlin, SlidingBlock) {
  const double mu = 0.3, r = 0.5e-3, rho = 2500, v0 = 0.1;
  System s;
  const int m = s.materials.add(material(1e7, 0.3, rho, mu, 0.5, 0.5));
  s.options.body.gravity = Vec3(0, 0, -9.81);
  const double mass = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  s.materials.finalize();
  const double estar = s.materials.pair(m, m).e_star;
  const double delta = std::pow(3 * mass * 9.81 / (4 * estar * std::sqrt(r)), 2.0 / 3.0);
  s.particles.add(Vec3(0, 0, r - delta), 2 * r, rho, m, Vec3(v0, 0, 0));
  s.particles.inv_inertia[0] = 0;  // no rotation
  add_floor(s, m);
  s.set_effects({"hertz", "damping", "mindlin", "gravity"});
  const auto ts = choose_time_step(s, 0.1);
  s.init(ts.dt);
  // let the normal contact settle and the spring reach sliding, then measure the deceleration
  s.run(static_cast<long>(2e-3 / ts.dt));
  const double t0 = s.time(), v_a = s.particles.v[0].x();
  s.run(static_cast<long>(10e-3 / ts.dt));
  const double decel = (v_a - s.particles.v[0].x()) / (s.time() - t0);
  EXPECT_NEAR(decel, mu * 9.81, 0.01 * mu * 9.81);
}

// Rolling sphere with M_r = mu_r' R |F_cn|: a = (5/7) mu_r g / R with mu_r = mu_r' R (a length), so a = (5/7)
// mu_r' g.
TEST(Rolling, DecelerationFiveSevenths) {
  const double mur = 0.02, r = 0.5e-3, rho = 2500, v0 = 0.05;
  System s;
  const int m = s.materials.add(material(1e7, 0.3, rho, 0.5, 0.5, 0.5, 0, mur));
  s.options.body.gravity = Vec3(0, 0, -9.81);
  const double mass = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  s.materials.finalize();
  const double estar = s.materials.pair(m, m).e_star;
  const double delta = std::pow(3 * mass * 9.81 / (4 * estar * std::sqrt(r)), 2.0 / 3.0);
  s.particles.add(Vec3(0, 0, r - delta), 2 * r, rho, m, Vec3(v0, 0, 0), Vec3(0, v0 / (r - delta), 0));
  add_floor(s, m);
  s.set_effects({"hertz", "damping", "mindlin", "rolling", "gravity"});
  const auto ts = choose_time_step(s, 0.1);
  s.init(ts.dt);
  s.run(static_cast<long>(2e-3 / ts.dt));
  const double t0 = s.time(), v_a = s.particles.v[0].x();
  s.run(static_cast<long>(20e-3 / ts.dt));
  const double decel = (v_a - s.particles.v[0].x()) / (s.time() - t0);
  const double ref = 5.0 / 7.0 * mur * 9.81;
  EXPECT_NEAR(decel, ref, 0.02 * ref);
  // still rolling, not sliding: contact point at rest
  EXPECT_NEAR(s.particles.v[0].x() - s.particles.w[0].y() * r, 0.0, 1e-3 * v0);
}

}  // namespace
}  // namespace dpiflow::dem
