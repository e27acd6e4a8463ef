// Small impact scenes for the fast tests: a 20 um carrier with 16 drugs, reduced modulus, 2 m/s, short end
// window. (At 15 m/s the 20 um carrier sinks deeper into the wall than a drug is thick: the pinch rule embeds
// the drugs under it, hard_cases_test.cpp.)
#pragma once
#include <numbers>

#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/json.hpp"
#include "engine/core/stage.hpp"
#include "stages/impact/impact_model.hpp"
#include "stages/impact/impact_params.hpp"

namespace dpiflow::impact::testing {

inline Json small_impact(double velocity = 2, double angle_deg = 45, int orientation = 0) {
  return Json{{"carrier", {{"diameter", 20e-6}}},
              {"drug", {{"diameter", 2e-6}}},
              {"stiffness", "reduced"},
              {"velocity", velocity},
              {"angle", angle_deg * std::numbers::pi / 180},
              {"orientation", orientation},
              {"end_window", 10e-6},
              {"max_time", 200e-6}};
}

struct NullContext : StageContext {};

// Coats and runs one impact from parameters.
inline ImpactOutcome run(const Json& p) {
  const ImpactConfig c = impact_config(p);
  return run_impact(c, coat(c.coating));
}

// Finite fractions that sum to one, FPF_loaded within the aerosol, at the end and at every sample.
inline void expect_consistent(const ImpactOutcome& o) {
  EXPECT_TRUE(std::isfinite(o.af) && std::isfinite(o.rpf) && std::isfinite(o.dpf) &&
              std::isfinite(o.fpf_loaded));
  EXPECT_NEAR(o.af + o.rpf + o.dpf, 1.0, 1e-12);
  EXPECT_LE(o.fpf_loaded, o.af + 1e-12);
  for (const auto& p : o.series) EXPECT_NEAR(p.rpf + p.dpf + p.af, 1.0, 1e-12);
}

}  // namespace dpiflow::impact::testing
