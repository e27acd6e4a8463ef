#include "stages/dispersion/surface_input.hpp"

#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <string>

namespace dpiflow::dispersion {

namespace {

const char* const kResponses[] = {"fpf_loaded", "rpf_loaded", "dpf_loaded", "aerosol_fraction"};

double standard_normal(std::mt19937_64& rng) {
  auto uniform = [&rng] { return (double(rng() >> 11) + 0.5) * 0x1.0p-53; };  // in (0, 1)
  const double u1 = uniform(), u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// The shift's standard deviation for one response, or a negative value if the result lacks the fields.
double shift_sd(const Json& s) {
  if (!s.is_object() || !s.contains("rmse") || !s.contains("n") || !s.contains("p")) return -1;
  if (!s["rmse"].is_number() || !s["n"].is_number() || !s["p"].is_number()) return -1;
  const double rmse = s["rmse"].get<double>(), n = s["n"].get<double>(), p = s["p"].get<double>();
  if (!(n > 0) || !(p > 0) || !(rmse >= 0) || !std::isfinite(rmse)) return -1;
  return rmse * std::sqrt(std::min(1.0, p / n));
}

DiameterInterpolation::Eval bind_set(std::shared_ptr<const surface::SurfaceSet> set) {
  return [set](double v, double theta) { return set->eval(v, theta); };
}

}  // namespace

SurfaceRealisations read_surfaces(const std::vector<const UpstreamInput*>& ups, int draws,
                                  std::uint64_t seed) {
  SurfaceRealisations out;
  if (ups.empty()) throw StageError("dispersion: no surface upstream (needs: [inhaler, surface])");
  std::vector<Json> docs;
  std::vector<double> diameters;
  bool all_have_scale = true;
  for (const auto* up : ups) {
    auto set = std::make_shared<surface::SurfaceSet>(surface::SurfaceSet::from_json(up->result));
    diameters.push_back(set->carrier_diameter());
    out.fitted.add(set->carrier_diameter(), bind_set(set));
    docs.push_back(up->result);
    for (const char* r : kResponses) {
      const Json& surfaces = up->result.contains("surfaces") ? up->result["surfaces"] : Json();
      if (!surfaces.is_object() || !surfaces.contains(r) || shift_sd(surfaces[r]) < 0) all_have_scale = false;
    }
  }
  if (draws <= 0) {
    out.notes.push_back("surface_draws = 0: intervals over carriers only");
    return out;
  }
  if (!all_have_scale) {
    out.notes.push_back(
        "the surface result carries no residual scale (rmse, n, p) for every response: intervals over "
        "carriers "
        "only, the stage I scatter is not included");
    return out;
  }
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  for (int j = 0; j < draws; ++j) {
    DiameterInterpolation bank;
    for (std::size_t i = 0; i < docs.size(); ++i) {
      Json doc = docs[i];
      for (const char* r : kResponses) {
        Json& s = doc["surfaces"][r];
        const double shift = shift_sd(s) * standard_normal(rng);
        s["model"] = "(" + s["model"].get<std::string>() + ") + dispersion_shift";
        s["coefficients"]["dispersion_shift"] = shift;
      }
      auto set = std::make_shared<surface::SurfaceSet>(surface::SurfaceSet::from_json(doc));
      bank.add(diameters[i], bind_set(set));
    }
    out.redraws.push_back(std::move(bank));
  }
  out.ci_source = "carriers+stage1";
  out.notes.push_back(std::to_string(draws) +
                      " redraws of the surfaces, each response shifted by Normal(0, rmse*sqrt(p/n))");
  return out;
}
}  // namespace dpiflow::dispersion
