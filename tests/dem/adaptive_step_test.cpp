// The adaptive time step (system.hpp, AdaptiveStep): a Hertz impact that the starting step cannot resolve is
// resolved to the closed forms, the step grows back once the contact is over, a particle beyond the range
// cannot reach contact unseen, and a fixed step is what it was.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/stage.hpp"
#include "stages/dem/timestep.hpp"
#include "tests/dem/scene_helpers.hpp"

namespace dpiflow::dem {
namespace {
using testing::add_floor;
using testing::material;

struct Drop {
  System s;
  HertzImpact ref{};
  TimeStep ts;
};

// A 2 um sphere dropped at v onto a floor from `gap`, Hertz only, contact log on.
void drop(Drop& d, double v, double gap) {
  System& s = d.s;
  const int m = s.materials.add(material(1e8, 0.3, 1490));
  const int w = s.materials.add(material(2.5e9, 0.35, 1000));
  const double r = 1e-6;
  s.particles.add(Vec3(0, 0, r + gap), 2 * r, 1490, m, Vec3(0, 0, -v));
  add_floor(s, w);
  s.set_effects({"hertz"});
  s.enable_contact_log(true);
  s.materials.finalize();
  d.ref = hertz_impact(s.materials.pair(m, w).e_star, r, s.particles.mass[0], v);
  d.ts = choose_time_step(s, v);
}

TEST(AdaptiveStep, HertzCoefficientGivesTheContactTimeAtAnySpeed) {
  Drop d;
  drop(d, 2.0, 1e-6);
  for (double v : {0.1, 2.0, 40.0}) {
    const auto at_v = choose_time_step(d.s, v);
    EXPECT_NEAR(d.ts.hertz_coefficient * std::pow(v, -0.2), at_v.t_contact, 1e-12 * at_v.t_contact);
  }
}

TEST(AdaptiveStep, ResolvesAnImpactTheStartingStepCannot) {
  Drop d;
  const double v = 2.0;
  drop(d, v, 1e-6);  // 1 um above the floor: beyond the 100 nm lookahead at the start
  auto& a = d.s.options.adaptive;
  a.cap = d.ref.contact_time / 3;  // a cap that would give three steps per contact
  a.hertz_coefficient = d.ts.hertz_coefficient;
  a.steps_per_contact = 300;
  d.s.init(a.cap);
  EXPECT_DOUBLE_EQ(d.s.interaction_range(), 0.1e-6);  // hertz alone has none: the lookahead, 0.05 x 2 um
  testing::run_until_contacts(d.s, 1, 100000);
  ASSERT_EQ(d.s.contact_log().size(), 1u);
  const auto& c = d.s.contact_log()[0];
  EXPECT_NEAR(c.t_end - c.t_start, d.ref.contact_time, 0.01 * d.ref.contact_time);
  EXPECT_NEAR(c.peak_overlap, d.ref.max_overlap, 0.01 * d.ref.max_overlap);
  EXPECT_NEAR(c.peak_force, d.ref.max_force, 0.01 * d.ref.max_force);
  EXPECT_NEAR(d.s.particles.v[0].z(), v, 1e-3 * v);  // elastic: the rebound speed is the impact speed
  // the contact was taken at its own resolution (the stored energy keeps the step small through it)...
  const double dt_contact = d.ref.contact_time / 300;
  EXPECT_NEAR(d.s.stats().dt_min, dt_contact, 0.05 * dt_contact);
  EXPECT_GT(d.s.stats().dt_max, 10 * dt_contact);
  // ...and once apart, the step grows back to the cap or the lookahead bound, range / (2 |v|)
  d.s.run(200);
  EXPECT_NEAR(d.s.dt(), std::min(a.cap, 0.1e-6 / (2 * v)), 1e-9 * d.s.dt());
  EXPECT_LT(d.s.largest_approach(), 1e-12);  // nothing in range any more
}

TEST(AdaptiveStep, AFastParticleIsSeenBeforeItTouches) {
  // 40 m/s from 5 um above the floor with a cap of 1 us: without the lookahead bound the first step would
  // carry it 40 um, through the floor
  Drop d;
  const double v = 40.0;
  drop(d, v, 5e-6);
  auto& a = d.s.options.adaptive;
  a.cap = 1e-6;
  a.hertz_coefficient = d.ts.hertz_coefficient;
  d.s.init(1e-12);
  d.s.run(1);
  EXPECT_DOUBLE_EQ(d.s.dt(), 1.05e-12);  // nothing in range: the step grows by `growth` per step
  const double bound = 0.1e-6 / (2 * v);
  double dt_apart = 0, dt_touching = 1;
  int steps_in_range = 0;
  d.s.run(100000, [&](const System& s) {
    const double gap = s.particles.x[0].z() - 1e-6;
    if (gap > 0 && s.contact_log().empty()) {
      dt_apart = std::max(dt_apart, s.dt());
      steps_in_range += gap <= s.interaction_range() ? 1 : 0;
    }
    if (gap < 0) dt_touching = std::min(dt_touching, s.dt());
    return s.contact_log().empty();
  });
  ASSERT_EQ(d.s.contact_log().size(), 1u);
  EXPECT_LE(dt_apart, bound * (1 + 1e-9));  // never more than half the range per step on the way down
  EXPECT_GE(steps_in_range, 2);
  EXPECT_NEAR(dt_touching, d.ref.contact_time / 30, 0.05 * d.ref.contact_time / 30);
  const auto& c = d.s.contact_log()[0];
  EXPECT_NEAR(c.peak_overlap, d.ref.max_overlap, 0.02 * d.ref.max_overlap);
  EXPECT_NEAR(c.t_end - c.t_start, d.ref.contact_time, 0.05 * d.ref.contact_time);
}

// Two 2 um spheres approaching head-on at v each, in free space: the lookahead bound (range / (2 max |v|))
// must keep the pair in sight at the closing speed 2 v, so the contact is taken at its own resolution.
TEST(AdaptiveStep, APairClosingAtTwiceTheSpeedIsSeenBeforeItTouches) {
  System s;
  const int m = s.materials.add(material(1e8, 0.3, 1490));
  const double r = 1e-6, v = 20.0;
  s.particles.add(Vec3(-r - 2.5e-6, 0, 0), 2 * r, 1490, m, Vec3(v, 0, 0));
  s.particles.add(Vec3(r + 2.5e-6, 0, 0), 2 * r, 1490, m, Vec3(-v, 0, 0));
  s.set_effects({"hertz"});
  s.enable_contact_log(true);
  s.materials.finalize();
  const HertzImpact ref = hertz_impact(s.materials.pair(m, m).e_star, r / 2, s.particles.mass[0] / 2, 2 * v);
  auto& a = s.options.adaptive;
  a.cap = 1e-6;
  a.hertz_coefficient = choose_time_step(s, 2 * v).hertz_coefficient;
  s.init(1e-12);
  double dt_apart = 0;
  int steps_in_range = 0;
  s.run(200000, [&](const System& sys) {
    const double gap = (sys.particles.x[1] - sys.particles.x[0]).norm() - 2 * r;
    if (gap > 0 && sys.contact_log().empty()) {
      dt_apart = std::max(dt_apart, sys.dt());
      steps_in_range += gap <= sys.interaction_range() ? 1 : 0;
    }
    return sys.contact_log().empty();
  });
  ASSERT_EQ(s.contact_log().size(), 1u);
  EXPECT_LE(dt_apart, 0.1e-6 / (2 * v) * (1 + 1e-9));  // at most the range per step at 2 v
  EXPECT_GE(steps_in_range, 1);  // seen apart, so the next step is the contact's (t_c / 30 at 2 v)
  const auto& c = s.contact_log()[0];
  EXPECT_NEAR(c.peak_overlap, ref.max_overlap, 0.02 * ref.max_overlap);
  EXPECT_NEAR(c.t_end - c.t_start, ref.contact_time, 0.05 * ref.contact_time);
}

TEST(AdaptiveStep, RunUntilTakesWholeFixedSteps) {
  Drop d;
  drop(d, 2.0, 1e-6);
  d.s.init(1e-9);
  d.s.run_until(250e-9);
  EXPECT_EQ(d.s.stats().steps, 250);
  d.s.run_until(1e-6);
  EXPECT_EQ(d.s.stats().steps, 1000);
  EXPECT_EQ(d.s.stats().dt_min, 1e-9);
  EXPECT_EQ(d.s.stats().dt_max, 1e-9);
  EXPECT_FALSE(d.s.adaptive());
}

TEST(AdaptiveStep, InvalidSettingsAreRefused) {
  Drop d;
  drop(d, 2.0, 1e-6);
  d.s.options.adaptive.cap = 1e-9;  // hertz_coefficient left at 0
  EXPECT_THROW(d.s.init(1e-9), StageError);
  d.s.options.adaptive.hertz_coefficient = d.ts.hertz_coefficient;
  d.s.options.adaptive.growth = 0.5;
  EXPECT_THROW(d.s.init(1e-9), StageError);
}

}  // namespace
}  // namespace dpiflow::dem
