// The threshold velocity below which an impact releases no drug, derived from the impact data
// (docs/surfaces.md).
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace dpiflow::surface {

struct Threshold {
  double velocity = 0;  // m/s
  std::string method;   // "interpolated", "extrapolated", "none_released", "given"
  std::string note;     // one sentence for the result and the warnings
};

// `samples`: (impact velocity in m/s, release fraction 1 - rpf_loaded) of every impact. The release is
// averaged per sampled velocity; the threshold is where that mean first reaches `level`: interpolated
// linearly between the last sampled speed below `level` and the first above it, or, when even the lowest
// sampled speed releases more than `level`, extrapolated linearly from the two lowest sampled speeds (bounded
// to [0, lowest speed]).
Threshold derive_threshold(const std::vector<std::pair<double, double>>& samples, double level);

}  // namespace dpiflow::surface
