// SurfaceSet: the evaluation the dispersion stage uses. Always consistent, thresholds, ramps, clamp/refuse.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/stage.hpp"
#include "stages/surface/surface_eval.hpp"

using dpiflow::Json;
using dpiflow::StageError;
using namespace dpiflow::surface;

namespace {

Json surface(const std::string& model, Json coef) {
  return Json{{"model", model}, {"coefficients", coef}, {"domain", {{"v", {5, 20}}, {"theta", {15, 90}}}}};
}

// Deliberately inconsistent raw surfaces: the sum leaves 1, fpf exceeds aerosol, values leave [0, 1].
Json inconsistent(const std::string& ood = "clamp", double threshold = 0) {
  return Json{{"carrier_diameter", 1e-4},
              {"variables", {{"v", "velocity_m_s"}, {"theta", "angle_deg"}}},
              {"surfaces",
               {{"aerosol_fraction", surface("a + b*v + c*theta", {{"a", -0.2}, {"b", 0.06}, {"c", 0.002}})},
                {"fpf_loaded", surface("a + b*v", {{"a", 0.0}, {"b", 0.05}})},
                {"rpf_loaded", surface("a + b*v + c*theta^2", {{"a", 1.3}, {"b", -0.07}, {"c", 1e-5}})},
                {"dpf_loaded", surface("a + b*theta", {{"a", -0.05}, {"b", 0.002}})}}},
              {"threshold_velocity", threshold},
              {"out_of_domain", ood}};
}

}  // namespace

TEST(SurfaceEval, AlwaysConsistentFiniteAndInUnitRange) {
  auto set = SurfaceSet::from_json(inconsistent());
  int outside = 0;
  for (double v = 0; v <= 40; v += 0.37)
    for (double t = 0; t <= 120; t += 1.3) {
      auto f = set.eval(v, t);
      for (double x : {f.fpf_loaded, f.rpf_loaded, f.dpf_loaded, f.aerosol_fraction}) {
        ASSERT_TRUE(std::isfinite(x));
        ASSERT_GE(x, 0.0);
        ASSERT_LE(x, 1.0);
      }
      ASSERT_NEAR(f.aerosol_fraction + f.rpf_loaded + f.dpf_loaded, 1.0, 1e-12) << v << " " << t;
      ASSERT_LE(f.fpf_loaded, f.aerosol_fraction);
      outside += f.outside_domain;
    }
  EXPECT_GT(outside, 0);
  // The raw surfaces really are inconsistent somewhere (so the test is not vacuous).
  auto raw = set.eval_raw(20, 90);
  EXPECT_GT(std::fabs(raw.aerosol_fraction + raw.rpf_loaded + raw.dpf_loaded - 1), 0.05);
}

TEST(SurfaceEval, ProjectionKeepsAConsistentPointUnchanged) {
  Json r = inconsistent();
  r["surfaces"]["aerosol_fraction"] = surface("a + b*v", {{"a", 0.1}, {"b", 0.01}});
  r["surfaces"]["rpf_loaded"] = surface("a - b*v", {{"a", 0.8}, {"b", 0.015}});
  r["surfaces"]["dpf_loaded"] = surface("a + b*v", {{"a", 0.1}, {"b", 0.005}});
  r["surfaces"]["fpf_loaded"] = surface("a*(0.1 + 0.01*v)", {{"a", 0.5}});
  auto f = SurfaceSet::from_json(r).eval(10, 45);
  EXPECT_NEAR(f.aerosol_fraction, 0.2, 1e-15);
  EXPECT_NEAR(f.rpf_loaded, 0.65, 1e-15);
  EXPECT_NEAR(f.dpf_loaded, 0.15, 1e-15);
  EXPECT_NEAR(f.fpf_loaded, 0.1, 1e-15);
  EXPECT_FALSE(f.outside_domain);
}

TEST(SurfaceEval, BelowThresholdReleasesNothingAndReleaseRampsUpToTheDomain) {
  auto set = SurfaceSet::from_json(inconsistent("clamp", 2.0));
  auto below = set.eval(1.5, 45);
  EXPECT_TRUE(below.below_threshold);
  EXPECT_EQ(below.rpf_loaded, 1.0);
  EXPECT_EQ(below.aerosol_fraction + below.dpf_loaded + below.fpf_loaded, 0.0);
  // Between the threshold (2 m/s) and the lowest sampled speed (5 m/s) release is linear in v.
  auto edge = set.eval(5, 45), mid = set.eval(3.5, 45);
  EXPECT_TRUE(mid.outside_domain);
  EXPECT_FALSE(mid.below_threshold);
  EXPECT_NEAR(mid.aerosol_fraction, 0.5 * edge.aerosol_fraction, 1e-14);
  EXPECT_NEAR(mid.fpf_loaded, 0.5 * edge.fpf_loaded, 1e-14);
  EXPECT_NEAR(mid.dpf_loaded, 0.5 * edge.dpf_loaded, 1e-14);
  EXPECT_GT(edge.aerosol_fraction, 0.0);
  EXPECT_NEAR(set.eval(2.0 + 1e-9, 45).aerosol_fraction, 0.0, 1e-9);  // continuous at the threshold
}

TEST(SurfaceEval, ClampOrRefuseOutsideTheDomain) {
  auto clamp = SurfaceSet::from_json(inconsistent("clamp"));
  auto a = clamp.eval(30, 120), b = clamp.eval(20, 90);
  EXPECT_TRUE(a.outside_domain);
  EXPECT_FALSE(b.outside_domain);
  EXPECT_EQ(a.aerosol_fraction, b.aerosol_fraction);
  EXPECT_EQ(a.fpf_loaded, b.fpf_loaded);
  auto refuse = SurfaceSet::from_json(inconsistent("refuse"));
  EXPECT_NO_THROW(refuse.eval(10, 45));
  try {
    refuse.eval(25, 45);
    FAIL() << "expected StageError";
  } catch (const StageError& e) {
    EXPECT_NE(std::string(e.what()).find("outside the fitted domain v in [5, 20]"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(clamp.eval(std::nan(""), 45), StageError);
}

TEST(SurfaceEval, MalformedDocumentsAreRefused) {
  EXPECT_THROW(SurfaceSet::from_json(Json::array()), StageError);
  Json r = inconsistent();
  r["surfaces"].erase("dpf_loaded");
  EXPECT_THROW(SurfaceSet::from_json(r), StageError);
  r = inconsistent();
  r["surfaces"]["fpf_loaded"]["coefficients"].erase("b");
  EXPECT_THROW(SurfaceSet::from_json(r), StageError);
  r = inconsistent();
  r["out_of_domain"] = "extrapolate";
  EXPECT_THROW(SurfaceSet::from_json(r), StageError);
  r = inconsistent();
  r["surfaces"]["fpf_loaded"]["model"] = "a + (b*v";
  EXPECT_THROW(SurfaceSet::from_json(r), StageError);
  auto ok = SurfaceSet::from_json(inconsistent());
  SurfaceSet copy = ok;  // copyable
  EXPECT_EQ(copy.carrier_diameter(), 1e-4);
}
