#include "stages/dispersion/diameter_interpolation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/core/stage.hpp"

namespace dpiflow::dispersion {
namespace {

constexpr double kRelTol = 1e-6;

bool same_diameter(double a, double b) {
  return std::abs(a - b) <= kRelTol * std::max(std::abs(a), std::abs(b));
}

surface::Fractions mix(const surface::Fractions& lo, const surface::Fractions& hi, double w) {
  surface::Fractions f;
  f.fpf_loaded = (1 - w) * lo.fpf_loaded + w * hi.fpf_loaded;
  f.rpf_loaded = (1 - w) * lo.rpf_loaded + w * hi.rpf_loaded;
  f.dpf_loaded = (1 - w) * lo.dpf_loaded + w * hi.dpf_loaded;
  f.aerosol_fraction = (1 - w) * lo.aerosol_fraction + w * hi.aerosol_fraction;
  f.outside_domain = lo.outside_domain || hi.outside_domain;
  f.below_threshold = lo.below_threshold || hi.below_threshold;
  return f;
}

}  // namespace

void DiameterInterpolation::add(double diameter_m, Eval eval) {
  if (!(diameter_m > 0) || !std::isfinite(diameter_m))
    throw StageError("dispersion: a surface has no valid carrier_diameter (" + std::to_string(diameter_m) +
                     " m)");
  for (const auto& e : sets_)
    if (same_diameter(e.diameter_m, diameter_m))
      throw StageError("dispersion: two surfaces for the same carrier diameter " +
                       std::to_string(diameter_m * 1e6) + " um");
  sets_.push_back({diameter_m, std::move(eval)});
  std::sort(sets_.begin(), sets_.end(),
            [](const Entry& a, const Entry& b) { return a.diameter_m < b.diameter_m; });
}

double DiameterInterpolation::min_diameter() const {
  return sets_.empty() ? 0 : sets_.front().diameter_m;
}
double DiameterInterpolation::max_diameter() const {
  return sets_.empty() ? 0 : sets_.back().diameter_m;
}
std::vector<double> DiameterInterpolation::diameters() const {
  std::vector<double> out;
  for (const auto& e : sets_) out.push_back(e.diameter_m);
  return out;
}

surface::Fractions DiameterInterpolation::eval(double v_m_s, double theta_deg, double diameter_m,
                                               bool* extrapolated) const {
  if (sets_.empty()) throw StageError("dispersion: no surface to evaluate");
  if (extrapolated) *extrapolated = false;
  // exact match (within tolerance)
  for (const auto& e : sets_)
    if (same_diameter(e.diameter_m, diameter_m)) return e.eval(v_m_s, theta_deg);
  if (diameter_m < sets_.front().diameter_m || diameter_m > sets_.back().diameter_m) {
    if (extrapolated) *extrapolated = true;
    return (diameter_m < sets_.front().diameter_m ? sets_.front() : sets_.back()).eval(v_m_s, theta_deg);
  }
  auto hi = std::upper_bound(sets_.begin(), sets_.end(), diameter_m,
                             [](double d, const Entry& e) { return d < e.diameter_m; });
  auto lo = hi - 1;
  const double w = (diameter_m - lo->diameter_m) / (hi->diameter_m - lo->diameter_m);
  return mix(lo->eval(v_m_s, theta_deg), hi->eval(v_m_s, theta_deg), w);
}

}  // namespace dpiflow::dispersion
