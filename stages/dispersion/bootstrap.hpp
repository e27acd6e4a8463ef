// Seeded percentile bootstrap of the join's load-weighted means.
//
// `realisations[j]` holds every carrier's balance computed with the j-th realisation of the stage I surfaces
// (j = 0: the fitted surfaces; further ones: surfaces redrawn from the stage I replicate scatter, if the
// surface result allows it). Each bootstrap sample draws one realisation uniformly (always 0 if there is only
// one) and resamples the carriers with replacement; the interval is the (1-level)/2 and (1+level)/2 quantiles
// (linear interpolation between order statistics) of the resampled statistic. Same inputs and seed, same
// intervals: the generator is std::mt19937_64, whose sequence the C++ standard fixes, and indices are drawn
// as rng() % n.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "stages/dispersion/join.hpp"

namespace dpiflow::dispersion {

struct Interval {
  double lo = 0, hi = 0;
  bool valid = false;  // false if no sample had the statistic (e.g. fpf_emitted with nothing emitted)
};

struct BootstrapCI {
  Interval fpf_loaded, fpf_emitted, device_deposition, coarse_aerosol, on_carriers_exit, on_carriers_retained;
  int samples = 0;
  double level = 0.95;
};

BootstrapCI bootstrap(const std::vector<std::vector<CarrierBalance>>& realisations, int samples, double level,
                      std::uint64_t seed);

// Quantile q in [0, 1] of `values` (sorted in place), linear between order statistics; values must not be
// empty.
double quantile(std::vector<double>& values, double q);

}  // namespace dpiflow::dispersion
