// The dispersion stage run through the registry with real SurfaceSet evaluation
// (stages/surface/surface_eval.hpp) of hand-made surface results in the documented format.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/registry.hpp"
#include "stages/dispersion/register.hpp"
#include "stages/dispersion/surface_input.hpp"

namespace dpiflow::dispersion {
namespace {

Json response(const std::string& model, const Json& coefficients) {
  return {{"model", model},
          {"variables", {"v", "theta"}},
          {"coefficients", coefficients},
          {"domain", {{"v", {5.0, 20.0}}, {"theta", {15.0, 90.0}}}}};
}

// Constant fractions that are exact in binary: aerosol 1/4, fpf 1/8, dpf 1/8, rpf 5/8.
Json constant_surface(double diameter_m) {
  return {{"carrier_diameter", diameter_m},
          {"variables", {{"v", "velocity_m_s"}, {"theta", "angle_deg"}}},
          {"surfaces",
           {{"fpf_loaded", response("a", {{"a", 0.125}})},
            {"rpf_loaded", response("a", {{"a", 0.625}})},
            {"dpf_loaded", response("a", {{"a", 0.125}})},
            {"aerosol_fraction", response("a", {{"a", 0.25}})}}},
          {"threshold_velocity", 0.0},
          {"out_of_domain", "clamp"}};
}

// Linear surfaces that leave [0, 1] near the domain edges (fpf < 0 at low v, rpf > 1 at low v).
Json dipping_surface(double diameter_m) {
  Json s = constant_surface(diameter_m);
  s["surfaces"]["fpf_loaded"] = response("a + b*v", {{"a", -0.05}, {"b", 0.012}});
  s["surfaces"]["aerosol_fraction"] = response("a + b*v", {{"a", -0.08}, {"b", 0.025}});
  s["surfaces"]["dpf_loaded"] = response("a + b*theta", {{"a", -0.02}, {"b", 0.001}});
  s["surfaces"]["rpf_loaded"] = response("a + b*v + c*theta", {{"a", 1.1}, {"b", -0.025}, {"c", -0.001}});
  return s;
}

UpstreamInput inhaler_task(int n_carriers, int impacts, double v0, double dv) {
  UpstreamInput up;
  up.name = "inhaler";
  up.stage = "inhaler";
  up.key = std::string(64, 'b');
  up.params = {{"carrier", {{"diameter", 100e-6}}}, {"inlet_velocity", 30.0}};
  Rows carriers, coll;
  carriers.columns = {"carrier", "carrier_diameter_um", "exit_time_s", "retained", "n_impacts"};
  coll.columns = {"carrier", "k", "t_s", "partner", "impact_velocity_m_s", "impact_angle_deg"};
  for (int i = 0; i < n_carriers; ++i) {
    carriers.data.push_back({i, 100.0, 1.0, 0, impacts});
    for (int k = 1; k <= impacts; ++k)
      coll.data.push_back(
          {i, k, 0.001 * k, "wall", v0 + dv * ((k * 7 + i * 3) % 23), 5.0 + 3.8 * ((k + i) % 23)});
  }
  up.tables = {{"inhaler_carrier", carriers}, {"inhaler_collision", coll}};
  return up;
}

UpstreamInput surface_task(const Json& result) {
  UpstreamInput up;
  up.name = "surface";
  up.stage = "surface";
  up.key = std::string(64, 'c');
  up.result = result;
  return up;
}

StageOutput run_stage(const std::vector<UpstreamInput>& ups, Json params = Json::object()) {
  StageRegistry reg;
  register_dispersion_stages(reg);
  const StageSpec* spec = reg.find("dispersion");
  StageInput in;
  in.stage = "dispersion";
  in.key = std::string(64, 'd');
  in.params = params;
  in.upstream = ups;
  StageContext ctx;
  return spec->run(in, ctx);
}

TEST(SurfaceJoin, ConstantSurfaceGivesTheClosedForm) {
  const int n = 9;
  const auto out = run_stage({inhaler_task(4, n, 6.0, 0.5), surface_task(constant_surface(100e-6))});
  const double r = 0.625;
  EXPECT_NEAR(out.result["fpf_loaded"].get<double>(), 0.125 * (1 - std::pow(r, n)) / (1 - r), 1e-14);
  EXPECT_NEAR(out.result["device_deposition"].get<double>(), 0.125 * (1 - std::pow(r, n)) / (1 - r), 1e-14);
  EXPECT_NEAR(out.result["on_carriers_exit"].get<double>(), std::pow(r, n), 1e-14);
  EXPECT_EQ(out.result["n_collisions"].get<int>(), 4 * n);
}

TEST(SurfaceJoin, DippingSurfaceNeverGivesNegativeFractions) {
  // velocities 0.5 .. 22.5 m/s and angles 5 .. 88.6 deg: inside and outside the 5-20 m/s, 15-90 deg domain
  const auto out = run_stage({inhaler_task(30, 400, 0.5, 1.0), surface_task(dipping_surface(100e-6))});
  const Rows& c = out.tables.at("dispersion_carrier");
  for (const auto& row : c.data) {
    double sum = 0;
    for (const char* name : {"fine", "coarse", "deposited", "remaining"}) {
      const auto idx = column_index(c, "dispersion_carrier", name, "test");
      const double x = row[idx].get<double>();
      EXPECT_GE(x, 0.0) << name;
      EXPECT_LE(x, 1.0) << name;
      sum += x;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
  EXPECT_GT(out.result["n_out_of_domain"].get<int>(), 0);
  EXPECT_EQ(out.result["n_guarded"].get<int>(), 0) << "SurfaceSet::eval is documented to be consistent";
  EXPECT_GE(out.result["fpf_loaded"].get<double>(), 0.0);
}

TEST(SurfaceJoin, InterpolatesBetweenTwoSurfaces) {
  Json small = constant_surface(70e-6), large = constant_surface(130e-6);
  small["surfaces"]["fpf_loaded"]["coefficients"]["a"] = 0.25;  // all aerosol fine at 70 um
  large["surfaces"]["fpf_loaded"]["coefficients"]["a"] = 0.0;   // none at 130 um
  const auto out = run_stage({inhaler_task(2, 1, 10.0, 0.0), surface_task(small), surface_task(large)},
                             {{"bootstrap_samples", 0}});
  EXPECT_NEAR(out.result["fpf_loaded"].get<double>(), 0.125, 1e-14);  // 100 um: halfway
}

TEST(SurfaceJoin, StageOneScatterWidensTheIntervalWhenTheFitCarriesIt) {
  const auto inhaler = inhaler_task(200, 5, 6.0, 0.5);
  Json plain = dipping_surface(100e-6);
  const auto a = run_stage({inhaler, surface_task(plain)}, {{"bootstrap_samples", 400}});
  EXPECT_EQ(a.result["ci"]["source"], "carriers");
  Json with_scale = plain;
  for (auto& [name, s] : with_scale["surfaces"].items()) {
    s["rmse"] = 0.02;
    s["n"] = 96;
    s["p"] = 5;
  }
  const auto b = run_stage({inhaler, surface_task(with_scale)}, {{"bootstrap_samples", 400}});
  EXPECT_EQ(b.result["ci"]["source"], "carriers+stage1");
  EXPECT_DOUBLE_EQ(a.result["fpf_loaded"].get<double>(), b.result["fpf_loaded"].get<double>());
  auto width = [](const StageOutput& o) {
    const Json& iv = o.result["ci"]["intervals"]["fpf_loaded"];
    return iv[1].get<double>() - iv[0].get<double>();
  };
  EXPECT_GT(width(b), width(a));
  const auto b2 = run_stage({inhaler, surface_task(with_scale)}, {{"bootstrap_samples", 400}});
  EXPECT_EQ(b.result.dump(), b2.result.dump());  // seeded: same result
}

TEST(SurfaceJoin, MissingUpstreamsAreClearErrors) {
  EXPECT_THROW(run_stage({surface_task(constant_surface(1e-4))}), StageError);
  EXPECT_THROW(run_stage({inhaler_task(1, 1, 10, 0)}), StageError);
}

}  // namespace
}  // namespace dpiflow::dispersion
