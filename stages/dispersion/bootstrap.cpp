#include "stages/dispersion/bootstrap.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace dpiflow::dispersion {

double quantile(std::vector<double>& values, double q) {
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(q, 0.0, 1.0) * double(values.size() - 1);
  const std::size_t i = std::size_t(std::floor(pos));
  if (i + 1 >= values.size()) return values.back();
  const double frac = pos - double(i);
  return values[i] + frac * (values[i + 1] - values[i]);
}

BootstrapCI bootstrap(const std::vector<std::vector<CarrierBalance>>& realisations, int samples, double level,
                      std::uint64_t seed) {
  BootstrapCI ci;
  ci.samples = samples;
  ci.level = level;
  if (samples <= 0 || realisations.empty() || realisations.front().empty()) return ci;
  std::mt19937_64 rng(seed);
  const std::size_t n = realisations.front().size();
  std::vector<double> fpf, fpe, dep, coarse, exit, ret;
  std::vector<std::size_t> pick(n);
  for (int b = 0; b < samples; ++b) {
    const std::size_t j = realisations.size() > 1 ? std::size_t(rng() % realisations.size()) : 0;
    for (auto& p : pick) p = std::size_t(rng() % n);
    const Summary s = summarize(realisations[j], &pick);
    fpf.push_back(s.fpf_loaded);
    if (s.fpf_emitted) fpe.push_back(*s.fpf_emitted);
    dep.push_back(s.device_deposition);
    coarse.push_back(s.coarse_aerosol);
    exit.push_back(s.on_carriers_exit);
    ret.push_back(s.on_carriers_retained);
  }
  const double qlo = (1 - level) / 2, qhi = (1 + level) / 2;
  auto interval = [&](std::vector<double>& v) {
    Interval iv;
    if (v.empty()) return iv;
    iv.lo = quantile(v, qlo);
    iv.hi = quantile(v, qhi);
    iv.valid = true;
    return iv;
  };
  ci.fpf_loaded = interval(fpf);
  ci.fpf_emitted = interval(fpe);
  ci.device_deposition = interval(dep);
  ci.coarse_aerosol = interval(coarse);
  ci.on_carriers_exit = interval(exit);
  ci.on_carriers_retained = interval(ret);
  return ci;
}

}  // namespace dpiflow::dispersion
