// Per-run statistics of a stage II collision log (the result summary of the `inhaler` stage): impact-velocity
// and angle distributions, impacts per carrier, energy per region, time series of carrier-wall vs
// carrier-carrier counts and energies, residence times.
#pragma once
#include <string>
#include <vector>

#include "engine/core/json.hpp"
#include "stages/inhaler/collision_log.hpp"

namespace dpiflow::inhaler {

// Name of a region index as used in the log: the Aerolizer's wall regions, then "chamber" and "barrel" for
// carrier-carrier impacts located in the chamber or in the bore.
std::string region_name(int region);

struct Histogram {
  std::vector<double> edges;
  std::vector<double> counts;
  Json to_json() const { return Json{{"edges", edges}, {"counts", counts}}; }
};
Histogram histogram(const std::vector<double>& values, double lo, double hi, int bins);

Json summarize(const RunLog& log, double series_bin);

}  // namespace dpiflow::inhaler
