// The dispersion stage's work once its inputs are read: walk every carrier, summarise, bootstrap, and lay out
// the result document and the rows of dispersion_result and dispersion_carrier. Separate from the stage
// declaration so that tests can drive it with hand-made fractions.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/stage.hpp"
#include "stages/dispersion/diameter_interpolation.hpp"
#include "stages/dispersion/inhaler_input.hpp"
#include "stages/dispersion/join.hpp"

namespace dpiflow::dispersion {

struct JoinSettings {
  JoinOptions join;
  int bootstrap_samples = 1000;
  double confidence = 0.95;
  std::uint64_t seed = 1;
  int surface_draws = 50;
};

// From the stage's canonical params (defaults applied by the engine; missing keys take the defaults above).
JoinSettings settings_from_params(const Json& params);

struct SurfaceRealisations {
  DiameterInterpolation fitted;  // the fitted surfaces
  std::vector<DiameterInterpolation>
      redraws;                         // surfaces redrawn from the stage I replicate scatter (may be empty)
  std::string ci_source = "carriers";  // "carriers" or "carriers+stage1"
  std::vector<std::string> notes;      // why stage I scatter was or was not used
};

StageOutput join_output(const InhalerData& inhaler, const SurfaceRealisations& surfaces,
                        const JoinSettings& settings, StageContext* ctx = nullptr);

// Column names of the two tables, in order (also used by the stage declaration).
const std::vector<std::string>& result_columns();
const std::vector<std::string>& carrier_columns();

}  // namespace dpiflow::dispersion
