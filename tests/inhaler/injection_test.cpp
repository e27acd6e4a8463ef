// Stage II injection schedule: carriers leave the capsule ends evenly over the capsule emptying time, which
// is injection.capsule_revolutions turns at the spin rate omega = 45 Q rpm unless injection.duration is given
// (docs/inhaler.md "Dynamics").
#include <cmath>

#include <gtest/gtest.h>

#include "stages/inhaler/carrier_tracker.hpp"
#include "stages/inhaler/inhaler_stage.hpp"

using namespace dpiflow;
using namespace dpiflow::inhaler;

namespace {
InhalerConfig scene(double v, int count) {
  InhalerConfig c;
  c.inlet_velocity = v;
  c.count = count;
  return c;
}
double rpm_at(const InhalerConfig& c) {
  return 45.0 * dem::flow_rate_from_inlet_velocity(c.geometry, c.inlet_velocity) * 60000.0;
}
}  // namespace

TEST(InhalerInjection, CapsuleEmptiesOverItsRevolutions) {
  const auto c40 = scene(40, 20);
  const double T = emptying_time(c40);
  EXPECT_NEAR(T, 70.0 / (rpm_at(c40) / 60.0), 1e-12);  // 70 turns at 4968 rpm
  EXPECT_NEAR(T, 0.845, 0.01);
  // a fixed number of turns: the emptying time falls as 1/Q
  EXPECT_NEAR(emptying_time(scene(30, 1)) / emptying_time(scene(50, 1)), 50.0 / 30.0, 1e-9);
  // an explicit duration wins
  auto fixed = c40;
  fixed.injection_duration = 0.2;
  EXPECT_DOUBLE_EQ(emptying_time(fixed), 0.2);
}

TEST(InhalerInjection, CarriersLeaveEvenlyFromAlternatingEnds) {
  const auto cfg = scene(40, 20);
  const auto flow = make_flow(cfg);
  CarrierTracker tr(cfg, *flow);
  tr.inject_from_capsule();
  const auto& c = tr.carriers();
  ASSERT_EQ(c.size(), 20u);
  const double T = emptying_time(cfg);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_NEAR(c[i].t_inject, T * i / 20.0, 1e-12);
    EXPECT_EQ(c[i].end, i % 2 == 0 ? 1 : -1);
  }
  EXPECT_GT(c.back().t_inject, 0.75);  // the release lasts most of a second, not 0.2 s
}

TEST(InhalerInjection, StageReportsTheEmptyingTime) {
  Json p = {{"inlet_velocity", 30.0}, {"carrier", {{"count", 2}}}, {"end_time", 1e-3}};
  const auto cfg = config_from_params(p);
  EXPECT_DOUBLE_EQ(emptying_time(cfg), 70.0 / (rpm_at(cfg) / 60.0));
  const auto out = make_output(cfg, run_inhaler(cfg));
  EXPECT_NEAR(out.result["injection_duration_s"].get<double>(), emptying_time(cfg), 1e-12);
  p["injection"] = {{"capsule_revolutions", 35.0}};
  EXPECT_NEAR(emptying_time(config_from_params(p)), 0.5 * emptying_time(cfg), 1e-12);
}
