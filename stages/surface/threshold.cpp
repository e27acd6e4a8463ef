#include "stages/surface/threshold.hpp"

#include <algorithm>
#include <map>
#include <sstream>

namespace dpiflow::surface {

Threshold derive_threshold(const std::vector<std::pair<double, double>>& samples, double level) {
  std::map<double, std::pair<double, int>> by_v;  // velocity -> (sum of release, count)
  for (auto [v, r] : samples) {
    auto& acc = by_v[v];
    acc.first += r;
    acc.second += 1;
  }
  std::vector<std::pair<double, double>> mean;  // ascending velocity
  for (const auto& [v, acc] : by_v) mean.push_back({v, acc.first / acc.second});
  Threshold t;
  std::ostringstream os;
  os.precision(6);
  if (mean.empty()) {
    t.method = "none_released";
    return t;
  }
  std::size_t k = 0;
  while (k < mean.size() && mean[k].second <= level) ++k;
  if (k == mean.size()) {
    t.velocity = mean.back().first;
    t.method = "none_released";
    os << "no sampled velocity releases more than " << level
       << " of the drug: threshold set to the highest sampled "
       << "velocity " << t.velocity << " m/s";
  } else if (k > 0) {
    auto [v0, r0] = mean[k - 1];
    auto [v1, r1] = mean[k];
    t.velocity = v0 + (level - r0) / (r1 - r0) * (v1 - v0);
    t.method = "interpolated";
    os << "release reaches " << level << " between the sampled velocities " << v0 << " and " << v1
       << " m/s: threshold " << t.velocity << " m/s (linear interpolation)";
  } else if (mean.size() >= 2 && mean[1].second > mean[0].second) {
    auto [v0, r0] = mean[0];
    auto [v1, r1] = mean[1];
    t.velocity = std::clamp(v0 - (r0 - level) / (r1 - r0) * (v1 - v0), 0.0, v0);
    t.method = "extrapolated";
    os << "even the lowest sampled velocity " << v0 << " m/s releases " << r0 << " > " << level
       << ": threshold " << t.velocity
       << " m/s extrapolated linearly from the two lowest speeds; sample lower "
       << "velocities to measure it";
  } else {
    t.velocity = 0;
    t.method = "extrapolated";
    os << "even the lowest sampled velocity " << mean[0].first << " m/s releases " << mean[0].second << " > "
       << level
       << " and the release does not grow with velocity there: threshold 0 (release ramps linearly from 0 "
          "m/s)";
  }
  t.note = os.str();
  return t;
}

}  // namespace dpiflow::surface
