// The `surface` stage run on hand-built fan-in inputs (impact results of one carrier diameter).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "engine/core/stage.hpp"
#include "stages/surface/register.hpp"
#include "stages/surface/surface_eval.hpp"
#include "stages/surface/threshold.hpp"

using namespace dpiflow;

namespace {

double af_true(double v, double t) {
  return 0.02 + 0.01 * v + 0.0005 * t;
}
double dpf_true(double v, double t) {
  return 0.01 + 0.002 * v + 0.0002 * t;
}

Json defaults(const StageSpec& s) {
  Json p = Json::object();
  for (const auto& ps : s.params) p[ps.path] = ps.default_value;
  return p;
}

UpstreamInput impact(double v, double theta_deg, int o, double d, double af, double dpf, double fpf) {
  UpstreamInput u;
  u.name = "impact";
  u.stage = "impact";
  u.key = "k" + std::to_string(int(v * 100)) + "_" + std::to_string(int(theta_deg)) + "_" + std::to_string(o);
  u.params = {{"velocity", v},
              {"angle", theta_deg * std::numbers::pi / 180},
              {"orientation", o},
              {"carrier", {{"diameter", d}}}};
  u.labels = {{"carrier.diameter", d}};
  u.result = {{"aerosol_fraction", af},
              {"dpf_loaded", dpf},
              {"rpf_loaded", 1 - af - dpf},
              {"fpf_loaded", fpf},
              {"fpf_aerosol", af > 0 ? fpf / af : 0}};
  return u;
}

StageInput group(std::vector<double> vs = {5, 10, 15, 20}, int orientations = 4, double noise = 0.002) {
  StageInput in;
  in.stage = "surface";
  in.key = "surface-test";
  int k = 0;
  for (double v : vs)
    for (double t : {15.0, 30.0, 45.0, 60.0, 75.0, 90.0})
      for (int o = 0; o < orientations; ++o, ++k) {
        double af = af_true(v, t) + noise * std::sin(1.3 * k),
               dp = dpf_true(v, t) + noise * std::cos(0.7 * k);
        in.upstream.push_back(impact(v, t, o, 1e-4, af, dp, 0.6 * af));
      }
  return in;
}

StageContext& ctx() {
  static StageContext c;
  return c;
}

std::string run_error(const StageSpec& s, const StageInput& in) {
  try {
    s.run(in, ctx());
  } catch (const StageError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SurfaceStage, FitsTheFourResponsesOfAGroup) {
  auto spec = surface::surface_stage_spec();
  auto in = group();
  in.params = defaults(spec);
  auto out = spec.run(in, ctx());
  ASSERT_TRUE(all_finite(out.result));
  EXPECT_EQ(out.result["carrier_diameter"].get<double>(), 1e-4);
  for (const char* r : {"fpf_loaded", "rpf_loaded", "dpf_loaded", "aerosol_fraction"}) {
    const Json& s = out.result["surfaces"][r];
    EXPECT_EQ(s["n"], 96) << r;
    EXPECT_EQ(s["solver"], "qr");
    EXPECT_GT(s["r2"].get<double>(), 0.95) << r;
    EXPECT_LT(s["ceres_agreement"]["fitted"].get<double>(), 1e-9);
    EXPECT_EQ(s["domain"]["v"], Json::array({5.0, 20.0}));
    EXPECT_EQ(s["domain"]["theta"][1].get<double>(), 90.0);
  }
  EXPECT_NEAR(out.result["surfaces"]["aerosol_fraction"]["coefficients"]["b"].get<double>(), 0.01, 1e-3);
  // Tables: one fit row per response, 5 coefficients each, one residual per impact and response.
  ASSERT_EQ(out.tables.at("surface_fit").data.size(), 4u);
  EXPECT_EQ(out.tables.at("surface_coef_row").data.size(), 20u);
  EXPECT_EQ(out.tables.at("surface_residual_row").data.size(), 4u * 96u);
  for (const auto& t : spec.tables) {
    const Rows& rows = out.tables.at(t.name);
    ASSERT_EQ(rows.columns.size(), t.columns.size()) << t.name;
    for (std::size_t c = 0; c < t.columns.size(); ++c) EXPECT_EQ(rows.columns[c], t.columns[c].name);
    for (const auto& row : rows.data) ASSERT_EQ(row.size(), t.columns.size());
    auto col =
        std::find(rows.columns.begin(), rows.columns.end(), "carrier_diameter_um") - rows.columns.begin();
    EXPECT_NEAR(rows.data[0][col].get<double>(), 100.0, 1e-9);
  }
  // The result evaluates through the contract, consistently and close to the truth.
  auto set = surface::SurfaceSet::from_json(out.result);
  auto f = set.eval(12, 50);
  EXPECT_NEAR(f.aerosol_fraction, af_true(12, 50), 0.003);
  EXPECT_NEAR(f.dpf_loaded, dpf_true(12, 50), 0.003);
  EXPECT_NEAR(f.fpf_loaded, 0.6 * af_true(12, 50), 0.003);
  EXPECT_NEAR(f.aerosol_fraction + f.rpf_loaded + f.dpf_loaded, 1, 1e-12);
  EXPECT_EQ(out.result["consistency"]["method"], "project");
  // Same linear model, data summing to 1 point by point: the independent fits sum to 1 as well.
  EXPECT_LT(out.result["consistency"]["max_sum_deviation"].get<double>(), 1e-10);
}

TEST(SurfaceStage, ThresholdIsExtrapolatedWhenEvenTheSlowestImpactReleases) {
  auto spec = surface::surface_stage_spec();
  auto in = group();
  in.params = defaults(spec);
  auto out = spec.run(in, ctx());
  EXPECT_EQ(out.result["threshold_method"], "extrapolated");
  double vt = out.result["threshold_velocity"].get<double>();
  // Mean release is ~ 0.06675 + 0.012*v (0.127 at 5 m/s): the line reaches 1% at -4.7 m/s, bounded to 0.
  EXPECT_EQ(vt, 0.0);
  bool warned = false;
  for (const auto& w : out.warnings) warned |= w.find("threshold") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(SurfaceStage, ThresholdIsInterpolatedFromSampledLowVelocities) {
  auto spec = surface::surface_stage_spec();
  auto in = group();
  for (double t : {15.0, 30.0, 45.0, 60.0, 75.0, 90.0})
    for (int o = 0; o < 4; ++o) in.upstream.push_back(impact(1.0, t, o, 1e-4, 0, 0, 0));  // nothing released
  in.params = defaults(spec);
  auto out = spec.run(in, ctx());
  EXPECT_EQ(out.result["threshold_method"], "interpolated");
  double vt = out.result["threshold_velocity"].get<double>();
  EXPECT_GT(vt, 1.0);
  EXPECT_LT(vt, 5.0);
  auto set = surface::SurfaceSet::from_json(out.result);
  EXPECT_TRUE(set.eval(0.5 * (1 + vt), 45).below_threshold);
  EXPECT_EQ(set.eval(0.5 * (1 + vt), 45).rpf_loaded, 1.0);
}

// The surface_grid table is what the report draws: its `used` column must be exactly what the dispersion
// stage gets from SurfaceSet::eval (consistent, zero release below the threshold), `raw` the fit as it is.
TEST(SurfaceStage, GridHoldsTheSurfacesAsTheJoinEvaluatesThem) {
  auto spec = surface::surface_stage_spec();
  auto in = group();
  for (double t : {15.0, 30.0, 45.0, 60.0, 75.0, 90.0})
    for (int o = 0; o < 4; ++o) in.upstream.push_back(impact(1.0, t, o, 1e-4, 0, 0, 0));
  in.params = defaults(spec);
  auto out = spec.run(in, ctx());
  auto set = surface::SurfaceSet::from_json(out.result);
  const Rows& g = out.tables.at("surface_grid_row");
  auto c = [&](const char* n) {
    return std::size_t(std::find(g.columns.begin(), g.columns.end(), n) - g.columns.begin());
  };
  // 45 velocities x (0, 5, ..., 90: the measured angles are among them) x 4 responses
  ASSERT_EQ(g.data.size(), 45u * 19u * 4u);
  std::map<std::pair<double, double>, std::map<std::string, double>> used;
  int below = 0, outside = 0;
  for (const auto& r : g.data) {
    const double v = r[c("velocity_m_s")].get<double>(), t = r[c("angle_deg")].get<double>();
    const std::string resp = r[c("response")].get<std::string>();
    const auto f = set.eval(v, t);
    const auto raw = set.eval_raw(v, t);
    const double want = resp == "fpf_loaded"   ? f.fpf_loaded
                        : resp == "rpf_loaded" ? f.rpf_loaded
                        : resp == "dpf_loaded" ? f.dpf_loaded
                                               : f.aerosol_fraction;
    const double want_raw = resp == "fpf_loaded"   ? raw.fpf_loaded
                            : resp == "rpf_loaded" ? raw.rpf_loaded
                            : resp == "dpf_loaded" ? raw.dpf_loaded
                                                   : raw.aerosol_fraction;
    EXPECT_EQ(r[c("used")].get<double>(), want) << resp << " at " << v << ", " << t;
    EXPECT_EQ(r[c("raw")].get<double>(), want_raw) << resp << " at " << v << ", " << t;
    EXPECT_EQ(r[c("below_threshold")].get<int>(), f.below_threshold ? 1 : 0);
    EXPECT_EQ(r[c("outside_domain")].get<int>(), f.outside_domain ? 1 : 0) << v << ", " << t;
    below += r[c("below_threshold")].get<int>();
    outside += r[c("outside_domain")].get<int>();
    used[{v, t}][resp] = want;
  }
  EXPECT_GT(below, 0) << "the grid starts at 0 m/s, below the interpolated threshold";
  EXPECT_GT(outside, 0) << "angles below 15 deg and velocities above 20 m/s are outside the domain";
  for (const auto& [vt, m] : used) {
    EXPECT_NEAR(m.at("aerosol_fraction") + m.at("rpf_loaded") + m.at("dpf_loaded"), 1.0, 1e-12);
    EXPECT_LE(m.at("fpf_loaded"), m.at("aerosol_fraction") + 1e-15);
  }
}

TEST(SurfaceStage, DeriveThresholdFormulas) {
  using surface::derive_threshold;
  // Interpolation: mean release 0 at 1 m/s, 0.05 at 3 m/s; level 0.01 -> 1 + 0.2*2 = 1.4 m/s.
  auto t = derive_threshold({{1, 0}, {1, 0}, {3, 0.04}, {3, 0.06}, {5, 0.2}}, 0.01);
  EXPECT_EQ(t.method, "interpolated");
  EXPECT_NEAR(t.velocity, 1.4, 1e-12);
  // Extrapolation: 0.11 at 5, 0.21 at 10 -> hits 0.01 at 0 m/s.
  t = derive_threshold({{5, 0.11}, {10, 0.21}}, 0.01);
  EXPECT_EQ(t.method, "extrapolated");
  EXPECT_NEAR(t.velocity, 0.0, 1e-12);
  t = derive_threshold({{5, 0.06}, {10, 0.16}}, 0.01);
  EXPECT_NEAR(t.velocity, 2.5, 1e-12);
  t = derive_threshold({{5, 0.0}, {10, 0.0}}, 0.01);
  EXPECT_EQ(t.method, "none_released");
  EXPECT_EQ(t.velocity, 10.0);
}

TEST(SurfaceStage, BadGroupsGiveClearErrors) {
  auto spec = surface::surface_stage_spec();
  StageInput empty;
  empty.params = defaults(spec);
  EXPECT_NE(run_error(spec, empty).find("empty group"), std::string::npos);

  auto in = group();
  in.params = defaults(spec);
  in.upstream[7].result["fpf_loaded"] = nullptr;  // a NaN arrives as null in JSON
  auto msg = run_error(spec, in);
  EXPECT_NE(msg.find("has no numeric result 'fpf_loaded'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("impact task k"), std::string::npos) << msg;

  in = group();
  in.params = defaults(spec);
  in.upstream[3].params["carrier"]["diameter"] = 1.3e-4;
  EXPECT_NE(run_error(spec, in).find("mixes carrier diameters"), std::string::npos);

  // One angle only: theta never varies, the message names the coefficients.
  in = StageInput{};
  in.params = defaults(spec);
  for (double v : {5.0, 10.0, 15.0, 20.0})
    for (int o = 0; o < 3; ++o) in.upstream.push_back(impact(v, 45, o, 1e-4, 0.1 * o, 0.01, 0.05));
  msg = run_error(spec, in);
  EXPECT_NE(msg.find("theta never varies"), std::string::npos) << msg;
  EXPECT_NE(msg.find("fit of fpf_loaded (carrier diameter 100 um)"), std::string::npos) << msg;
}

TEST(SurfaceStage, InverseVarianceWeightsNeedReplicates) {
  auto spec = surface::surface_stage_spec();
  auto in = group({5, 10, 15, 20}, 1);
  in.params = defaults(spec);
  in.params["weights"] = "inverse_variance";
  EXPECT_NE(run_error(spec, in).find("has a single replicate"), std::string::npos);
  in = group();
  in.params = defaults(spec);
  in.params["weights"] = "inverse_variance";
  auto out = spec.run(in, ctx());
  EXPECT_TRUE(all_finite(out.result));
  // Without weights a single replicate per point is an ordinary fit.
  in = group({5, 10, 15, 20}, 1);
  in.params = defaults(spec);
  EXPECT_EQ(run_error(spec, in), "");
}

TEST(SurfaceStage, CheckReportsBadParameters) {
  auto spec = surface::surface_stage_spec();
  auto p = defaults(spec);
  p["model"] = "a + b*(v";
  p["variables"]["w"] = "speed";
  p["bounds"] = {{"a", {1, 0}}};
  std::vector<Diagnostic> problems;
  spec.check(p, problems);
  ASSERT_EQ(problems.size(), 3u);
  bool model = false, var = false, bounds = false;
  for (const auto& d : problems) {
    model |= d.path == "model" && d.message.find("column 9") != std::string::npos;
    var |= d.path == "variables.w";
    bounds |= d.path == "bounds.a";
  }
  EXPECT_TRUE(model && var && bounds);
  problems.clear();
  spec.check(defaults(spec), problems);
  EXPECT_TRUE(problems.empty());
}

TEST(SurfaceStage, DeterministicAndOrderIndependent) {
  auto spec = surface::surface_stage_spec();
  auto in = group();
  in.params = defaults(spec);
  auto a = spec.run(in, ctx());
  std::reverse(in.upstream.begin(), in.upstream.end());
  auto b = spec.run(in, ctx());
  EXPECT_EQ(a.result.dump(), b.result.dump());
  EXPECT_EQ(a.tables.at("surface_coef_row").data.dump(), b.tables.at("surface_coef_row").data.dump());
}
