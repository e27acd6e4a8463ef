#include "stages/dispersion/dispersion_run.hpp"

#include <cmath>
#include <sstream>

#include "stages/dispersion/bootstrap.hpp"
#include "stages/dispersion/compensated_sum.hpp"

namespace dpiflow::dispersion {
namespace {

template <class T>
T param_or(const Json& params, const char* key, T fallback) {
  if (params.is_object() && params.contains(key) && !params[key].is_null()) return params[key].get<T>();
  return fallback;
}

Json opt(const std::optional<double>& v) {
  return v ? Json(*v) : Json(nullptr);
}
Json lo(const Interval& iv) {
  return iv.valid ? Json(iv.lo) : Json(nullptr);
}
Json hi(const Interval& iv) {
  return iv.valid ? Json(iv.hi) : Json(nullptr);
}

std::vector<CarrierBalance> walk_all(const InhalerData& inhaler, const DiameterInterpolation& bank,
                                     const JoinOptions& options) {
  const FractionFn fn = [&bank](double v, double theta, double d) { return bank.eval(v, theta, d); };
  std::vector<CarrierBalance> out;
  out.reserve(inhaler.carriers.size());
  for (const auto& c : inhaler.carriers) out.push_back(walk_carrier(c, fn, options));
  return out;
}

}  // namespace

const std::vector<std::string>& result_columns() {
  static const std::vector<std::string> cols = {"carrier_diameter_um",
                                                "inlet_velocity_m_s",
                                                "flow_rate_l_min",
                                                "fpf_loaded",
                                                "fpf_loaded_lo",
                                                "fpf_loaded_hi",
                                                "fpf_emitted",
                                                "fpf_emitted_lo",
                                                "fpf_emitted_hi",
                                                "device_deposition",
                                                "device_deposition_lo",
                                                "device_deposition_hi",
                                                "coarse_aerosol",
                                                "on_carriers_exit",
                                                "on_carriers_exit_lo",
                                                "on_carriers_exit_hi",
                                                "on_carriers_retained",
                                                "emitted",
                                                "n_carriers",
                                                "n_exited",
                                                "n_retained",
                                                "n_collisions",
                                                "n_out_of_domain",
                                                "n_below_threshold",
                                                "n_diameter_extrapolated",
                                                "n_guarded",
                                                "ci_level",
                                                "bootstrap_samples",
                                                "ci_source"};
  return cols;
}

const std::vector<std::string>& carrier_columns() {
  static const std::vector<std::string> cols = {"carrier",         "diameter_um",       "weight", "n_impacts",
                                                "n_out_of_domain", "n_below_threshold", "fine",   "coarse",
                                                "deposited",       "remaining",         "exited"};
  return cols;
}

JoinSettings settings_from_params(const Json& params) {
  JoinSettings s;
  s.join.count_carrier_collisions = param_or<bool>(params, "count_carrier_collisions", false);
  s.join.load_exponent = param_or<double>(params, "load_exponent", 3.0);
  s.bootstrap_samples = param_or<int>(params, "bootstrap_samples", 1000);
  s.confidence = param_or<double>(params, "confidence", 0.95);
  s.seed = param_or<std::uint64_t>(params, "seed", 1);
  s.surface_draws = param_or<int>(params, "surface_draws", 50);
  return s;
}

StageOutput join_output(const InhalerData& inhaler, const SurfaceRealisations& surfaces,
                        const JoinSettings& settings, StageContext* ctx) {
  if (surfaces.fitted.empty()) throw StageError("dispersion: no surface to join with");
  if (inhaler.carriers.empty()) throw StageError("dispersion: the inhaler task has no carriers");
  StageOutput out;

  std::vector<std::vector<CarrierBalance>> realisations;
  realisations.push_back(walk_all(inhaler, surfaces.fitted, settings.join));
  for (std::size_t j = 0; j < surfaces.redraws.size(); ++j) {
    if (ctx) ctx->progress(0.1 + 0.6 * double(j) / double(surfaces.redraws.size()), "stage I redraws");
    realisations.push_back(walk_all(inhaler, surfaces.redraws[j], settings.join));
  }
  const auto& fitted = realisations.front();
  const Summary s = summarize(fitted);
  if (ctx) ctx->progress(0.7, "bootstrap");
  const BootstrapCI ci =
      bootstrap(realisations, settings.bootstrap_samples, settings.confidence, settings.seed);

  std::int64_t n_extrapolated = 0;
  CompensatedSum wsum, wd;
  for (const auto& c : inhaler.carriers) {
    const double tol = 1e-6 * c.diameter_m;
    if (c.diameter_m < surfaces.fitted.min_diameter() - tol ||
        c.diameter_m > surfaces.fitted.max_diameter() + tol)
      ++n_extrapolated;
  }
  for (const auto& b : fitted) {
    wsum += b.weight;
    wd += b.weight * b.diameter_m;
  }
  const double diameter_um =
      inhaler.carrier_diameter_m ? *inhaler.carrier_diameter_m * 1e6 : wd.value() / wsum.value() * 1e6;
  std::optional<double> flow_l_min;
  if (inhaler.flow_rate_m3_s) flow_l_min = *inhaler.flow_rate_m3_s * 60000.0;

  Json row = {diameter_um,
              opt(inhaler.inlet_velocity_m_s),
              opt(flow_l_min),
              s.fpf_loaded,
              lo(ci.fpf_loaded),
              hi(ci.fpf_loaded),
              opt(s.fpf_emitted),
              lo(ci.fpf_emitted),
              hi(ci.fpf_emitted),
              s.device_deposition,
              lo(ci.device_deposition),
              hi(ci.device_deposition),
              s.coarse_aerosol,
              s.on_carriers_exit,
              lo(ci.on_carriers_exit),
              hi(ci.on_carriers_exit),
              s.on_carriers_retained,
              s.emitted,
              s.n_carriers,
              s.n_exited,
              s.n_retained,
              s.n_collisions,
              s.n_out_of_domain,
              s.n_below_threshold,
              n_extrapolated,
              s.n_guarded,
              settings.confidence,
              settings.bootstrap_samples,
              surfaces.ci_source};
  Rows result_rows;
  result_rows.columns = result_columns();
  result_rows.data = Json::array({row});
  out.tables["dispersion_result"] = std::move(result_rows);

  Rows carrier_rows;
  carrier_rows.columns = carrier_columns();
  for (const auto& b : fitted)
    carrier_rows.data.push_back({b.id, b.diameter_m * 1e6, b.weight, b.n_impacts, b.n_out_of_domain,
                                 b.n_below_threshold, b.fine, b.coarse, b.deposited, b.remaining,
                                 b.exited ? 1 : 0});
  out.tables["dispersion_carrier"] = std::move(carrier_rows);

  Json& r = out.result;
  r["carrier_diameter"] = diameter_um * 1e-6;
  r["inlet_velocity"] = opt(inhaler.inlet_velocity_m_s);
  r["flow_rate"] = opt(inhaler.flow_rate_m3_s);
  r["fpf_loaded"] = s.fpf_loaded;
  r["fpf_emitted"] = opt(s.fpf_emitted);
  r["device_deposition"] = s.device_deposition;
  r["coarse_aerosol"] = s.coarse_aerosol;
  r["on_carriers_exit"] = s.on_carriers_exit;
  r["on_carriers_retained"] = s.on_carriers_retained;
  r["emitted"] = s.emitted;
  r["n_carriers"] = s.n_carriers;
  r["n_collisions"] = s.n_collisions;
  r["n_out_of_domain"] = s.n_out_of_domain;
  r["n_below_threshold"] = s.n_below_threshold;
  r["n_diameter_extrapolated"] = n_extrapolated;
  r["n_guarded"] = s.n_guarded;
  Json jci = Json::object();
  auto put = [&](const char* name, const Interval& iv) { jci[name] = Json::array({lo(iv), hi(iv)}); };
  put("fpf_loaded", ci.fpf_loaded);
  put("fpf_emitted", ci.fpf_emitted);
  put("device_deposition", ci.device_deposition);
  put("coarse_aerosol", ci.coarse_aerosol);
  put("on_carriers_exit", ci.on_carriers_exit);
  put("on_carriers_retained", ci.on_carriers_retained);
  r["ci"] = {{"level", settings.confidence},
             {"samples", settings.bootstrap_samples},
             {"seed", settings.seed},
             {"source", surfaces.ci_source},
             {"surface_realisations", realisations.size()},
             {"notes", surfaces.notes},
             {"intervals", jci}};
  Json diam = Json::array();
  for (double d : surfaces.fitted.diameters()) diam.push_back(d * 1e6);
  r["surface_diameters_um"] = diam;

  if (s.n_out_of_domain > 0) {
    std::ostringstream w;
    w << s.n_out_of_domain << " of " << s.n_collisions
      << " collisions were outside the surfaces' fitted (v, theta) domain and were evaluated at its edge";
    out.warnings.push_back(w.str());
  }
  if (n_extrapolated > 0)
    out.warnings.push_back(
        std::to_string(n_extrapolated) +
        " carriers have a diameter outside the fitted surfaces' diameters; the nearest surface "
        "was used");
  if (s.n_guarded > 0)
    out.warnings.push_back(std::to_string(s.n_guarded) +
                           " collisions had inconsistent fractions that the join's guard repaired");
  if (!s.fpf_emitted) out.warnings.push_back("no drug was emitted: fpf_emitted is undefined (NULL)");
  if (ctx) ctx->progress(1.0, "done");
  return out;
}

}  // namespace dpiflow::dispersion
