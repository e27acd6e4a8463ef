// Small impact scenes for the fast tests: a 20 um carrier with 16 drugs, reduced modulus, 2 m/s, short end
// window. (At 15 m/s the 20 um carrier sinks deeper into the wall than a drug is thick: hard_cases_test.cpp.)
#pragma once
#include <numbers>

#include "engine/core/json.hpp"
#include "engine/core/stage.hpp"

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

}  // namespace dpiflow::impact::testing
