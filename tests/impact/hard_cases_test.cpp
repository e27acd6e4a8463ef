// Hard cases on the smallest scenes, each with a time cap: finite, conserved, classified - or a clear
// diagnostic.
#include <cmath>

#include <gtest/gtest.h>

#include "stages/impact/impact_model.hpp"
#include "stages/impact/impact_params.hpp"
#include "tests/impact/impact_helpers.hpp"

namespace dpiflow::impact {
namespace {
using testing::expect_consistent;
using testing::run;
using testing::small_impact;

TEST(HardCases, GrazingFiveDegrees) {
  const auto o = run(small_impact(2, 5, 0));
  expect_consistent(o);
  EXPECT_GT(o.first_contact, 0);
}

TEST(HardCases, HeadOnNinetyDegrees) {
  const auto o = run(small_impact(2, 90, 1));
  expect_consistent(o);
  EXPECT_EQ(o.end_reason, "stable");
}

TEST(HardCases, ZeroHamakerConstant) {
  Json p = small_impact(2, 45, 2);
  for (const char* g : {"carrier", "drug", "wall"}) p[g]["hamaker"] = 0.0;
  // without adhesion nothing holds the coating: the coated state is built with a nominal pull, then released
  const auto o = run(p);
  expect_consistent(o);
}

// The small scene with the physical modulus and a short window (the step is ~6x smaller).
Json physical_small(const char* dt_rule) {
  Json p = small_impact(2, 45, 3);
  p["stiffness"] = "physical";
  p["end_window"] = 3e-6;
  p["max_time"] = 30e-6;
  p["dt_rule"] = dt_rule;
  return p;
}

TEST(HardCases, PhysicalModulusWithDerivedStep) {
  const Json p = physical_small("launch");
  const auto o = run(p);
  expect_consistent(o);
  // the step derived at launch resolves the stiffest pair: 0.1 of the drug's Rayleigh time (3.60 ns at 3.45
  // GPa)
  EXPECT_NEAR(o.dt, 0.36e-9, 0.01e-9);
}

// The reduced modulus at 15 m/s: the 20 um carrier sinks ~1.7 um into the wall, more than a drug under it can
// take. With the pinch rule (default) the drugs under the carrier are embedded in the wall and counted as
// deposited; the run finishes classified. With the rule off it must stop with a diagnostic naming the pinch,
// never return a drug behind the wall.
TEST(HardCases, ReducedModulusPinchedDrugIsEmbedded) {
  const auto o = run(small_impact(15, 45, 0));
  expect_consistent(o);
  EXPECT_GT(o.embedded, 0);
  EXPECT_GE(o.dpf * o.drug_count, o.embedded - 1e-9);
}

TEST(HardCases, ReducedModulusPinchWithoutRuleStopsWithDiagnostic) {
  Json p = small_impact(15, 45, 0);
  p["pinch_overlap"] = 0.0;
  try {
    const auto o = run(p);
    FAIL() << "expected the pinch diagnostic, got af = " << o.af;
  } catch (const StageError& e) {
    EXPECT_NE(std::string(e.what()).find("pinched between body 0"), std::string::npos) << e.what();
  }
}

TEST(HardCases, CreatedOverlappingGivesDiagnostic) {
  // a coated state whose drugs sit 0.8 r inside the carrier
  const ImpactConfig c = impact_config(small_impact(2, 45, 0));
  CoatedState st = coat(c.coating);
  for (auto& x : st.drugs) x *= (st.carrier_radius + 0.2 * st.drug_radius) / x.norm();
  try {
    run_impact(c, st);
    FAIL();
  } catch (const StageError& e) {
    EXPECT_NE(std::string(e.what()).find("created overlapping"), std::string::npos) << e.what();
  }
}

TEST(HardCases, FiftyMetresPerSecond) {
  Json p = small_impact(50, 45, 0);
  p["end_window"] = 5e-6;
  p["max_time"] = 40e-6;
  const auto o = run(p);
  expect_consistent(o);
  EXPECT_GT(o.first_contact, 0);
  EXPECT_GT(o.embedded, 0);  // at 50 m/s the reduced-modulus carrier pinches the drugs under it
}

// The adaptive step (dt_rule: adaptive, the default) on the fastest case: the impact is taken at about the
// launch rule's resolution (30 steps per Hertz contact at the speed of approach, here the normal 35 m/s
// rather than the launch rule's 50 m/s), the rest of the run at larger steps, and it ends classified in fewer
// steps.
TEST(HardCases, AdaptiveStepAtFiftyMetresPerSecond) {
  Json p = small_impact(50, 45, 0);
  p["end_window"] = 5e-6;
  p["max_time"] = 40e-6;
  p["dt_rule"] = "launch";
  const auto launch = run(p);
  p["dt_rule"] = "adaptive";
  const auto o = run(p);
  expect_consistent(o);
  EXPECT_GT(o.embedded, 0);
  EXPECT_LE(o.dt_min, 1.1 * launch.dt);
  EXPECT_GE(o.dt_min, 0.5 * launch.dt);
  EXPECT_GT(o.dt_max, 1.5 * launch.dt);
  EXPECT_LT(o.steps, launch.steps);
  EXPECT_NEAR(o.dt, o.end_time / static_cast<double>(o.steps), 1e-15);
}

TEST(HardCases, AdaptiveStepHeadOnAndPhysicalModulus) {
  Json p = small_impact(2, 90, 1);
  p["dt_rule"] = "adaptive";
  const auto o = run(p);
  expect_consistent(o);
  EXPECT_EQ(o.end_reason, "stable");
  const auto ph = run(physical_small("adaptive"));
  expect_consistent(ph);
  EXPECT_LE(ph.dt_max, 0.36e-9 * 1.01);  // never above the cap, 0.1 x the drug's Rayleigh time
}

TEST(HardCases, JkrImpactStaysFinite) {
  Json p = small_impact(2, 45, 1);
  p["effects"] = {"jkr", "damping", "mindlin", "rolling", "drag", "gravity"};
  const auto o = run(p);
  expect_consistent(o);
}

}  // namespace
}  // namespace dpiflow::impact
