// The `surface` stage: a fan-in task (needs: impact, group_by: carrier.diameter) fitting one response surface
// per response to every impact of one carrier diameter. docs/surfaces.md documents the parameters and
// outputs.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "engine/core/json_path.hpp"
#include "engine/core/param_spec.hpp"
#include "stages/surface/expression.hpp"
#include "stages/surface/fit.hpp"
#include "stages/surface/register.hpp"
#include "stages/surface/surface_eval.hpp"
#include "stages/surface/threshold.hpp"

namespace dpiflow::surface {
namespace {

const std::vector<std::string> kResponses = {"fpf_loaded", "rpf_loaded", "dpf_loaded", "aerosol_fraction"};
const std::vector<std::string> kAllResponses = {"fpf_loaded", "rpf_loaded", "dpf_loaded", "aerosol_fraction",
                                                "fpf_aerosol"};
const std::vector<std::string> kColumns = {"velocity_m_s", "angle_deg", "carrier_diameter_um"};
const char* const kDefaultModel = "a + b*v + c*theta + d*v^2 + e*theta^2";

// A number of an upstream task: its parameter at `path` (nested or flat), else its label.
double upstream_number(const UpstreamInput& u, const std::string& path, bool required) {
  const Json* v = json_at(u.params, path);
  if (!v) v = json_at(u.labels, path);
  if (!v || !v->is_number()) {
    if (!required) return 0;
    throw StageError("surface: upstream task " + u.key.substr(0, 12) + " (" + u.name +
                     ") has no numeric parameter '" + path + "'");
  }
  return v->get<double>();
}

std::string short_num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

struct Point {
  double v, theta_deg, d_m, d_um, orientation;
  std::string key;
  std::map<std::string, double> y;
};

Json model_for(const Json& params, const std::string& response) {
  if (params.contains("models") && params["models"].is_object() && params["models"].contains(response))
    return params["models"][response];
  return params.value("model", std::string(kDefaultModel));
}

std::vector<std::string> var_names(const Json& params) {
  std::vector<std::string> names;
  for (auto it = params["variables"].begin(); it != params["variables"].end(); ++it)
    names.push_back(it.key());
  return names;
}

void check_params(const Json& params, std::vector<Diagnostic>& problems) {
  auto problem = [&](const std::string& path, const std::string& msg) {
    problems.push_back({"", 0, 0, path, msg});
  };
  if (!params.contains("variables") || !params["variables"].is_object() || params["variables"].empty()) {
    problem("variables",
            "must map model variable names to columns, e.g. {v: velocity_m_s, theta: angle_deg}");
    return;
  }
  for (auto it = params["variables"].begin(); it != params["variables"].end(); ++it) {
    const std::string& k = it.key();
    bool ident = !k.empty() && (std::isalpha(static_cast<unsigned char>(k[0])) || k[0] == '_') &&
                 std::all_of(k.begin(), k.end(),
                             [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
    if (!ident) problem("variables." + k, "a variable name must be an identifier (letters, digits, _)");
    if (!it.value().is_string() ||
        std::find(kColumns.begin(), kColumns.end(), it.value().get<std::string>()) == kColumns.end())
      problem("variables." + k, "must be one of velocity_m_s, angle_deg, carrier_diameter_um");
  }
  auto names = var_names(params);
  auto check_model = [&](const std::string& path, const Json& m) {
    if (!m.is_string()) return problem(path, "a model is a string expression");
    try {
      auto e = Expression::parse(m.get<std::string>(), names);
      if (e.coefficients().empty()) problem(path, "the model has no coefficients to fit");
      for (const auto& c : e.coefficients())
        if (c == "exp" || c == "log" || c == "sqrt") problem(path, "'" + c + "' is a function and needs '('");
    } catch (const ExpressionError& err) {
      problem(path, std::string("bad model expression: ") + err.what());
    }
  };
  check_model("model", params.value("model", Json(kDefaultModel)));
  if (params.contains("models")) {
    if (!params["models"].is_object())
      problem("models", "must map a response to its model");
    else
      for (auto it = params["models"].begin(); it != params["models"].end(); ++it) {
        if (std::find(kAllResponses.begin(), kAllResponses.end(), it.key()) == kAllResponses.end())
          problem("models." + it.key(),
                  "unknown response (fpf_loaded, rpf_loaded, dpf_loaded, aerosol_fraction, fpf_aerosol)");
        check_model("models." + it.key(), it.value());
      }
  }
  if (params.contains("responses") && params["responses"].is_array()) {
    for (const auto& r : kResponses)
      if (std::find(params["responses"].begin(), params["responses"].end(), Json(r)) ==
          params["responses"].end())
        problem("responses", "must include " + r + " (the evaluation needs the four fractions)");
  }
  for (const char* key : {"bounds", "start"}) {
    if (!params.contains(key)) continue;
    if (!params[key].is_object()) {
      problem(key, "must map coefficient names to values");
      continue;
    }
    for (auto it = params[key].begin(); it != params[key].end(); ++it) {
      bool ok = std::string(key) == "start" ? it.value().is_number()
                                            : it.value().is_array() && it.value().size() == 2 &&
                                                  it.value()[0].is_number() && it.value()[1].is_number() &&
                                                  it.value()[0].get<double>() <= it.value()[1].get<double>();
      if (!ok)
        problem(std::string(key) + "." + it.key(), std::string(key) == "start"
                                                       ? "a start value is a number"
                                                       : "bounds are [lower, upper] with lower <= upper");
    }
  }
}

FitOptions options_from(const Json& params) {
  FitOptions o;
  std::string loss = params.value("loss", std::string("none"));
  o.loss = loss == "huber" ? Loss::Huber : loss == "cauchy" ? Loss::Cauchy : Loss::None;
  o.loss_scale = params.value("loss_scale", 0.01);
  std::string cv = params.value("cross_validation", std::string("loo"));
  o.cv = cv == "kfold" ? CvMethod::KFold : cv == "none" ? CvMethod::None : CvMethod::Loo;
  o.folds = params.value("cv_folds", 5);
  if (params.contains("bounds") && params["bounds"].is_object())
    for (auto it = params["bounds"].begin(); it != params["bounds"].end(); ++it)
      o.bounds[it.key()] = {it.value()[0].get<double>(), it.value()[1].get<double>()};
  if (params.contains("start") && params["start"].is_object())
    for (auto it = params["start"].begin(); it != params["start"].end(); ++it)
      o.start[it.key()] = it.value().get<double>();
  return o;
}

StageOutput run_surface(const StageInput& in, StageContext& ctx) {
  const Json& params = in.params;
  std::vector<Diagnostic> problems;
  check_params(params, problems);
  if (!problems.empty()) throw StageError("surface: params." + problems[0].path + ": " + problems[0].message);
  if (in.upstream.empty())
    throw StageError("surface: this group has no impact results (empty group): nothing to fit");

  std::vector<std::string> responses = kResponses;
  if (params.contains("responses") && params["responses"].is_array())
    responses = params["responses"].get<std::vector<std::string>>();

  // ---- gather the points, in a deterministic order --------------------------------------------------------
  std::vector<Point> pts;
  for (const auto& u : in.upstream) {
    Point pt;
    pt.key = u.key;
    pt.v = upstream_number(u, "velocity", true);
    pt.theta_deg = upstream_number(u, "angle", true) * 180.0 / std::numbers::pi;
    pt.d_m = upstream_number(u, "carrier.diameter", true);
    pt.d_um = pt.d_m * 1e6;
    pt.orientation = upstream_number(u, "orientation", false);
    for (const auto& r : responses) {
      if (!u.result.contains(r) || !u.result[r].is_number())
        throw StageError("surface: impact task " + u.key.substr(0, 12) + " (v = " + short_num(pt.v) +
                         " m/s, theta = " + short_num(pt.theta_deg) + " deg) has no numeric result '" + r +
                         "'");
      pt.y[r] = u.result[r].get<double>();
    }
    pts.push_back(std::move(pt));
  }
  std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) {
    return std::tie(a.v, a.theta_deg, a.orientation, a.key) <
           std::tie(b.v, b.theta_deg, b.orientation, b.key);
  });
  const double d_um = pts[0].d_um;
  for (const auto& pt : pts)
    if (std::fabs(pt.d_um - d_um) > 1e-9 * d_um)
      throw StageError("surface: the group mixes carrier diameters (" + short_num(d_um) + " and " +
                       short_num(pt.d_um) + " um): use group_by: carrier.diameter");

  auto names = var_names(params);
  std::vector<int> source;  // per variable: 0 velocity, 1 angle, 2 diameter
  for (const auto& nm : names) {
    std::string col = params["variables"][nm].get<std::string>();
    source.push_back(col == "velocity_m_s" ? 0 : col == "angle_deg" ? 1 : 2);
  }
  FitData base;
  for (const auto& pt : pts) {
    std::vector<double> x;
    for (int s : source) x.push_back(s == 0 ? pt.v : s == 1 ? pt.theta_deg : pt.d_um);
    base.x.push_back(std::move(x));
    base.point_labels.push_back("impact task " + pt.key.substr(0, 12) + " (v = " + short_num(pt.v) +
                                " m/s, theta = " + short_num(pt.theta_deg) + " deg)");
  }
  const FitOptions opts = options_from(params);
  const std::string weights = params.value("weights", std::string("none"));

  StageOutput out;
  Json surfaces = Json::object();
  Rows fit_rows{{"response",
                 "model",
                 "n",
                 "p",
                 "r2",
                 "adj_r2",
                 "rmse",
                 "cv_rmse",
                 "cv_method",
                 "cond",
                 "solver",
                 "ceres_agreement",
                 "constant_response",
                 "v_min_m_s",
                 "v_max_m_s",
                 "theta_min_deg",
                 "theta_max_deg",
                 "carrier_diameter_um",
                 "threshold_velocity_m_s",
                 "ceres_summary"},
                Json::array()};
  Rows coef_rows{{"response", "name", "value", "std_error", "carrier_diameter_um"}, Json::array()};
  Rows res_rows{{"response", "velocity_m_s", "angle_deg", "orientation", "observed", "fitted", "residual",
                 "carrier_diameter_um"},
                Json::array()};
  Rows grid_rows{{"response", "velocity_m_s", "angle_deg", "raw", "used", "outside_domain", "below_threshold",
                  "carrier_diameter_um"},
                 Json::array()};
  std::vector<FitResult> fits;
  for (std::size_t ri = 0; ri < responses.size(); ++ri) {
    const std::string& resp = responses[ri];
    ctx.progress(double(ri) / double(responses.size()), "fitting " + resp);
    FitData d = base;
    for (const auto& pt : pts) d.y.push_back(pt.y.at(resp));
    if (weights == "inverse_variance") {
      std::map<std::pair<double, double>, std::vector<double>> groups;
      for (const auto& pt : pts) groups[{pt.v, pt.theta_deg}].push_back(pt.y.at(resp));
      std::map<std::pair<double, double>, double> var;
      double mean_var = 0;
      for (const auto& [k, ys] : groups) {
        if (ys.size() < 2)
          throw StageError(
              "surface: weights: inverse_variance needs at least 2 replicates per (v, theta); (v = " +
              short_num(k.first) + " m/s, theta = " + short_num(k.second) + " deg) has a single replicate");
        double m = 0, s = 0;
        for (double y : ys) m += y;
        m /= double(ys.size());
        for (double y : ys) s += (y - m) * (y - m);
        var[k] = s / double(ys.size() - 1);
        mean_var += var[k] / double(groups.size());
      }
      double floor = mean_var > 0 ? 1e-3 * mean_var : 1.0;
      for (const auto& pt : pts) d.w.push_back(1.0 / std::max(var[{pt.v, pt.theta_deg}], floor));
    }
    Expression e;
    try {
      e = Expression::parse(model_for(params, resp).get<std::string>(), names);
    } catch (const ExpressionError& err) {
      throw StageError("surface: model of " + resp + ": " + err.what());
    }
    FitResult f;
    try {
      f = fit(e, d, opts);
    } catch (const FitError& err) {
      throw StageError("surface: fit of " + resp + " (carrier diameter " + short_num(d_um) +
                       " um): " + err.what());
    }
    for (const auto& wmsg : f.warnings) out.warnings.push_back(resp + ": " + wmsg);
    Json sj = f.to_json();
    sj["response"] = resp;
    surfaces[resp] = sj;
    auto optj = [](const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); };
    auto dom = [&](int src, bool hi) -> Json {
      for (std::size_t k = 0; k < names.size(); ++k)
        if (source[k] == src && f.domain.count(names[k]))
          return hi ? f.domain[names[k]].second : f.domain[names[k]].first;
      return nullptr;
    };
    fit_rows.data.push_back(Json::array({resp,
                                         f.model,
                                         f.n,
                                         f.p,
                                         f.r2,
                                         optj(f.adj_r2),
                                         f.rmse,
                                         optj(f.cv_rmse),
                                         f.cv_method,
                                         f.cond,
                                         f.solver,
                                         optj(f.agree_fitted),
                                         f.constant_response ? 1 : 0,
                                         dom(0, false),
                                         dom(0, true),
                                         dom(1, false),
                                         dom(1, true),
                                         d_um,
                                         nullptr,
                                         f.ceres_report}));
    for (std::size_t k = 0; k < f.coef_names.size(); ++k)
      coef_rows.data.push_back(Json::array({resp, f.coef_names[k], f.coef[k], optj(f.std_error[k]), d_um}));
    for (std::size_t i = 0; i < pts.size(); ++i)
      res_rows.data.push_back(Json::array(
          {resp, pts[i].v, pts[i].theta_deg, pts[i].orientation, d.y[i], f.fitted[i], f.residual[i], d_um}));
    fits.push_back(std::move(f));
  }

  // ---- threshold velocity -------------------------------------------------------------------------------
  Threshold thr;
  if (params.value("threshold", std::string("auto")) == "given") {
    thr.velocity = params.value("threshold_velocity", 0.0);
    thr.method = "given";
    thr.note = "threshold velocity given: " + short_num(thr.velocity) + " m/s";
  } else {
    std::vector<std::pair<double, double>> release;
    for (const auto& pt : pts) release.push_back({pt.v, 1.0 - pt.y.at("rpf_loaded")});
    thr = derive_threshold(release, params.value("release_level", 0.01));
    if (thr.method != "interpolated") out.warnings.push_back("threshold: " + thr.note);
  }
  for (auto& row : fit_rows.data) row[18] = thr.velocity;

  Json result;
  result["carrier_diameter"] = pts[0].d_m;
  result["variables"] = params["variables"];
  result["surfaces"] = surfaces;
  result["threshold_velocity"] = thr.velocity;
  result["threshold_method"] = thr.method;
  result["threshold_note"] = thr.note;
  result["release_level"] = params.value("release_level", 0.01);
  result["out_of_domain"] = params.value("out_of_domain", std::string("clamp"));
  result["n_points"] = pts.size();

  // ---- consistency: how far the raw fits are from it on a grid of the domain (the projection fixes it)
  // -----
  SurfaceSet set = SurfaceSet::from_json(result);
  double sum_dev = 0, fpf_excess = 0, below0 = 0, above1 = 0;
  const int G = 21;
  for (int a = 0; a < G; ++a)
    for (int b = 0; b < G; ++b) {
      double v = set.v_min() + (set.v_max() - set.v_min()) * a / (G - 1);
      double t = set.theta_min() + (set.theta_max() - set.theta_min()) * b / (G - 1);
      Fractions r = set.eval_raw(v, t);
      sum_dev = std::max(sum_dev, std::fabs(r.aerosol_fraction + r.rpf_loaded + r.dpf_loaded - 1));
      fpf_excess = std::max(fpf_excess, r.fpf_loaded - r.aerosol_fraction);
      for (double x : {r.fpf_loaded, r.rpf_loaded, r.dpf_loaded, r.aerosol_fraction}) {
        below0 = std::max(below0, -x);
        above1 = std::max(above1, x - 1);
      }
    }
  result["consistency"] = {{"method", "project"},
                           {"grid", std::to_string(G) + "x" + std::to_string(G)},
                           {"max_sum_deviation", sum_dev},
                           {"max_fpf_above_aerosol", std::max(0.0, fpf_excess)},
                           {"max_below_0", std::max(0.0, below0)},
                           {"max_above_1", std::max(0.0, above1)}};
  if (sum_dev > 0.05)
    out.warnings.push_back("consistency: the raw fits miss aerosol + rpf + dpf = 1 by up to " +
                           short_num(sum_dev) +
                           " inside the domain; evaluation projects onto the consistent set");
  // ---- the surfaces as the dispersion stage evaluates them (SurfaceSet::eval: threshold, ramp, clamp and
  // projection) next to the raw fits, on a grid over the measured angles and every 5 deg, from 0 to 1.1 x the
  // fastest impact: what the report draws, so that its lines are the values Eq. 6 uses. ------------------
  {
    std::set<double> angles;
    for (const auto& pt : pts) angles.insert(pt.theta_deg);
    for (int a = 0; a <= 90; a += 5) {  // a measured angle in radians comes back as 15.000000000000002 deg
      auto near = angles.lower_bound(a - 1e-6);
      if (near == angles.end() || *near > a + 1e-6) angles.insert(double(a));
    }
    double v_top = 0;
    for (const auto& pt : pts) v_top = std::max(v_top, pt.v);
    v_top *= 1.1;
    const int NV = 45;
    const bool refuse = result["out_of_domain"] == "refuse";
    for (double t : angles)
      for (int a = 0; a < NV; ++a) {
        const double v = v_top * a / (NV - 1);
        const Fractions raw = set.eval_raw(v, t);
        std::optional<Fractions> used;
        try {
          used = set.eval(v, t);
        } catch (const StageError&) {  // out_of_domain: refuse, and (v, t) is outside: no value
          if (!refuse) throw;
        }
        // as the join counts it (n_out_of_domain): below the threshold nothing is evaluated, so nothing is
        // out
        const bool outside = used ? used->outside_domain : true;
        auto row = [&](const char* r, double x_raw, double x_used) {
          grid_rows.data.push_back(
              Json::array({r, v, t, x_raw, used ? Json(x_used) : Json(nullptr), outside ? 1 : 0,
                           used && used->below_threshold ? 1 : 0, d_um}));
        };
        const Fractions u = used.value_or(Fractions{});
        row("fpf_loaded", raw.fpf_loaded, u.fpf_loaded);
        row("rpf_loaded", raw.rpf_loaded, u.rpf_loaded);
        row("dpf_loaded", raw.dpf_loaded, u.dpf_loaded);
        row("aerosol_fraction", raw.aerosol_fraction, u.aerosol_fraction);
      }
  }

  out.result = result;
  out.tables["surface_grid_row"] = grid_rows;
  out.tables["surface_fit"] = fit_rows;
  out.tables["surface_coef_row"] = coef_rows;
  out.tables["surface_residual_row"] = res_rows;
  ctx.progress(1.0, "done");
  return out;
}

}  // namespace

StageSpec surface_stage_spec() {
  StageSpec s;
  s.name = "surface";
  // 2: the surface_grid table (the surfaces as the join evaluates them, for the report); fits unchanged.
  s.version = "2";
  s.doc = "Response surfaces f(v, theta) of the impact results per carrier diameter (fan-in, Ceres + QR)";
  using namespace dpiflow::param;
  s.params = {
      text("model", kDefaultModel, {}, "model expression in the variables and named coefficients"),
      object("models", Json::object(), "per-response model overriding `model`, {fpf_loaded: \"...\"}"),
      object("variables", Json{{"v", "velocity_m_s"}, {"theta", "angle_deg"}, {"D", "carrier_diameter_um"}},
             "model variable -> column (velocity_m_s, angle_deg, carrier_diameter_um)"),
      text_list("responses", kResponses, kAllResponses, "responses to fit (the four fractions at least)"),
      text("loss", "none", {"none", "huber", "cauchy"}, "robust loss against outlier runs"),
      num("loss_scale", "", "", 0.01, 0.0, std::nullopt,
          "residual at which the robust loss starts to discount"),
      object("bounds", Json::object(), "coefficient -> [lower, upper]"),
      object("start", Json::object(), "start values of a nonlinear model's coefficients (default 0)"),
      text("weights", "none", {"none", "inverse_variance"},
           "point weights: none, or 1/variance of the replicates at (v, theta)"),
      text("consistency", "project", {"project"},
           "joint consistency: projected at evaluation (aerosol + rpf + dpf = 1, 0 <= fpf <= aerosol)"),
      text("out_of_domain", "clamp", {"clamp", "refuse"},
           "evaluation outside the data domain: clamp (counted) or refuse"),
      text("threshold", "auto", {"auto", "given"},
           "threshold velocity: auto (derived from the impact data) or given (threshold_velocity)"),
      num("threshold_velocity", "m/s", "m/s", 0.0, 0.0, std::nullopt,
          "impacts slower than this release nothing (threshold: given)"),
      num("release_level", "", "", 0.01, 0.0, 1.0,
          "release fraction 1 - rpf that defines the auto threshold"),
      text("cross_validation", "loo", {"loo", "kfold", "none"}, "cross-validation: loo, kfold or none"),
      integer("cv_folds", 5, 2.0, std::nullopt, "k of k-fold cross-validation"),
  };
  s.check = check_params;
  s.tables = {
      {"surface_fit",
       {{"response", ColumnType::Text, "fpf_loaded, rpf_loaded, dpf_loaded, aerosol_fraction"},
        {"model", ColumnType::Text, "model expression"},
        {"n", ColumnType::Integer, "data points"},
        {"p", ColumnType::Integer, "coefficients"},
        {"r2", ColumnType::Real, "coefficient of determination (weighted)"},
        {"adj_r2", ColumnType::Real, "adjusted R^2 (NULL if n = p)"},
        {"rmse", ColumnType::Real, "root mean square residual (weighted)"},
        {"cv_rmse", ColumnType::Real, "cross-validated RMSE (NULL if undefined)"},
        {"cv_method", ColumnType::Text, "loo, kfoldK or none"},
        {"cond", ColumnType::Real, "condition number of the centred, scaled design"},
        {"solver", ColumnType::Text, "qr (direct, checked by Ceres) or ceres"},
        {"ceres_agreement", ColumnType::Real, "max relative difference QR vs Ceres in the fitted values"},
        {"constant_response", ColumnType::Integer, "1 if every observation is the same"},
        {"v_min_m_s", ColumnType::Real, "domain"},
        {"v_max_m_s", ColumnType::Real, "domain"},
        {"theta_min_deg", ColumnType::Real, "domain"},
        {"theta_max_deg", ColumnType::Real, "domain"},
        {"carrier_diameter_um", ColumnType::Real, "carrier diameter of the group"},
        {"threshold_velocity_m_s", ColumnType::Real, "impacts slower than this release nothing"},
        {"ceres_summary", ColumnType::Text, "Ceres BriefReport"}},
       "one row per fitted response"},
      {"surface_coef_row",
       {{"response", ColumnType::Text, ""},
        {"name", ColumnType::Text, "coefficient name"},
        {"value", ColumnType::Real, "in the user's units (v in m/s, theta in deg)"},
        {"std_error", ColumnType::Real, "standard error (NULL if n = p)"},
        {"carrier_diameter_um", ColumnType::Real, ""}},
       "fitted coefficients"},
      {"surface_residual_row",
       {{"response", ColumnType::Text, ""},
        {"velocity_m_s", ColumnType::Real, ""},
        {"angle_deg", ColumnType::Real, ""},
        {"orientation", ColumnType::Real, ""},
        {"observed", ColumnType::Real, ""},
        {"fitted", ColumnType::Real, ""},
        {"residual", ColumnType::Real, "observed - fitted"},
        {"carrier_diameter_um", ColumnType::Real, ""}},
       "residual of every impact"},
  };
  s.tables.push_back(
      {"surface_grid_row",
       {{"response", ColumnType::Text, "fpf_loaded, rpf_loaded, dpf_loaded, aerosol_fraction"},
        {"velocity_m_s", ColumnType::Real, "grid: 45 velocities from 0 to 1.1 x the fastest impact"},
        {"angle_deg", ColumnType::Real, "grid: the measured angles and every 5 deg from 0 to 90"},
        {"raw", ColumnType::Real, "the fitted model as it is (may leave [0, 1], inconsistent)"},
        {"used", ColumnType::Real,
         "what the dispersion stage evaluates (threshold, ramp, clamp, projection); NULL where it refuses"},
        {"outside_domain", ColumnType::Integer,
         "1 where the join counts the point outside the domain (clamped to its edge)"},
        {"below_threshold", ColumnType::Integer, "1 below the threshold velocity (nothing released)"},
        {"carrier_diameter_um", ColumnType::Real, ""}},
       "the surfaces on a grid, raw and as used by Eq. 6"});
  s.views = {
      {"surface", "surface_fit", {}, true, "one row per fitted response with its diagnostics"},
      {"surface_grid",
       "surface_grid_row",
       {},
       false,
       "the surfaces on a grid, raw and as the join uses them"},
      {"surface_coef", "surface_coef_row", {}, false, "coefficients with standard errors"},
      {"surface_residual", "surface_residual_row", {}, false, "residual per impact point"},
  };
  s.run = run_surface;
  return s;
}

}  // namespace dpiflow::surface

namespace dpiflow {
void register_surface_stages(StageRegistry& registry) {
  registry.add(surface::surface_stage_spec());
}
}  // namespace dpiflow
