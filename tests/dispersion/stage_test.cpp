// The dispersion stage end to end on hand-made inputs: inhaler rows in, dispersion_result and
// dispersion_carrier rows out, with the declared columns, the overall mass balance, and errors that name
// table, row and column.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/registry.hpp"
#include "stages/dispersion/diameter_interpolation.hpp"
#include "stages/dispersion/dispersion_run.hpp"
#include "stages/dispersion/inhaler_input.hpp"
#include "stages/dispersion/register.hpp"

namespace dpiflow::dispersion {
namespace {

Fractions constant(double fpf, double af, double rpf) {
  Fractions f;
  f.fpf_loaded = fpf;
  f.aerosol_fraction = af;
  f.rpf_loaded = rpf;
  f.dpf_loaded = 1.0 - af - rpf;
  return f;
}

// A small inhaler task: `n` carriers, carrier i has i+1 wall impacts and one carrier-carrier collision;
// every fourth carrier is retained.
UpstreamInput inhaler_task(int n, double diameter_m = 100e-6) {
  UpstreamInput up;
  up.name = "inhaler";
  up.stage = "inhaler";
  up.key = std::string(64, 'a');
  up.params = {{"carrier", {{"diameter", diameter_m}}}, {"inlet_velocity", 40.0}, {"flow_rate", 0.00184}};
  Rows carriers;
  carriers.columns = {"carrier", "carrier_diameter_um", "exit_time_s", "retained", "n_impacts"};
  Rows coll;
  coll.columns = {"carrier", "k", "t_s", "partner", "partner_id", "impact_velocity_m_s", "impact_angle_deg"};
  for (int i = 0; i < n; ++i) {
    const bool retained = i % 4 == 3;
    carriers.data.push_back(
        {i, diameter_m * 1e6, retained ? Json(nullptr) : Json(0.1 * i), retained ? 1 : 0, i + 2});
    for (int k = 1; k <= i + 1; ++k)
      coll.data.push_back(
          {i, k, 0.01 * k, "wall", nullptr, 3.0 + 2.0 * k + 0.5 * i, 10.0 + 8.0 * ((k - 1) % 10)});
    coll.data.push_back({i, i + 2, 0.01 * (i + 2), "carrier", (i + 1) % n, 4.0, 30.0});
  }
  up.tables["inhaler_carrier"] = carriers;
  up.tables["inhaler_collision"] = coll;
  return up;
}

Fractions smooth(double v, double theta) {
  const double af = std::min(0.6, 0.01 * v + 0.001 * theta);
  const double dpf = 0.05;
  Fractions f = constant(0.4 * af, af, 1 - af - dpf);
  f.outside_domain = v > 20 || theta < 15;
  return f;
}

SurfaceRealisations one_surface(double diameter_m = 100e-6) {
  SurfaceRealisations s;
  s.fitted.add(diameter_m, smooth);
  return s;
}

std::size_t col(const Rows& r, const std::string& name) {
  return column_index(r, "t", name, "test");
}

TEST(DispersionStage, DeclaresItsTablesAndView) {
  StageRegistry reg;
  register_dispersion_stages(reg);
  const StageSpec* s = reg.find("dispersion");
  ASSERT_NE(s, nullptr);
  ASSERT_EQ(s->tables.size(), 2u);
  EXPECT_EQ(s->tables[0].name, "dispersion_result");
  EXPECT_EQ(s->tables[0].columns.size(), result_columns().size());
  EXPECT_EQ(s->views[0].name, "dispersion");
  // the output rows use exactly the declared columns
  const auto out = join_output(read_inhaler(inhaler_task(5)), one_surface(), JoinSettings{});
  for (const auto& t : s->tables) {
    ASSERT_TRUE(out.tables.count(t.name)) << t.name;
    const Rows& rows = out.tables.at(t.name);
    ASSERT_EQ(rows.columns.size(), t.columns.size());
    for (std::size_t i = 0; i < t.columns.size(); ++i) EXPECT_EQ(rows.columns[i], t.columns[i].name);
    for (const auto& r : rows.data) EXPECT_EQ(r.size(), t.columns.size());
  }
}

TEST(DispersionStage, OverallAndPerCarrierMassBalance) {
  const auto data = read_inhaler(inhaler_task(40));
  ASSERT_EQ(data.carriers.size(), 40u);
  JoinSettings settings;
  settings.bootstrap_samples = 200;
  const auto out = join_output(data, one_surface(), settings);
  const Rows& c = out.tables.at("dispersion_carrier");
  ASSERT_EQ(c.data.size(), 40u);
  for (const auto& r : c.data) {
    const double sum = r[col(c, "fine")].get<double>() + r[col(c, "coarse")].get<double>() +
                       r[col(c, "deposited")].get<double>() + r[col(c, "remaining")].get<double>();
    EXPECT_NEAR(sum, 1.0, 1e-12);
    // wall impacts only by default: carrier i has i+1
    EXPECT_EQ(r[col(c, "n_impacts")].get<int>(), r[col(c, "carrier")].get<int>() + 1);
    EXPECT_EQ(r[col(c, "exited")].get<int>(), r[col(c, "carrier")].get<int>() % 4 == 3 ? 0 : 1);
  }
  const Rows& res = out.tables.at("dispersion_result");
  ASSERT_EQ(res.data.size(), 1u);
  const Json& row = res.data[0];
  auto v = [&](const char* name) { return row[col(res, name)].get<double>(); };
  EXPECT_NEAR(v("fpf_loaded") + v("coarse_aerosol") + v("device_deposition") + v("on_carriers_exit") +
                  v("on_carriers_retained"),
              1.0, 1e-12);
  EXPECT_NEAR(v("emitted"), 1.0 - v("device_deposition") - v("on_carriers_retained"), 1e-12);
  EXPECT_NEAR(v("fpf_emitted"), v("fpf_loaded") / v("emitted"), 1e-12);
  EXPECT_DOUBLE_EQ(v("carrier_diameter_um"), 100.0);
  EXPECT_DOUBLE_EQ(v("inlet_velocity_m_s"), 40.0);
  EXPECT_NEAR(v("flow_rate_l_min"), 110.4, 1e-9);  // 1.84e-3 m^3/s
  EXPECT_EQ(v("n_carriers"), 40);
  EXPECT_EQ(v("n_retained"), 10);
  EXPECT_EQ(v("n_collisions"), 40 * 41 / 2);
  EXPECT_LE(v("fpf_loaded_lo"), v("fpf_loaded"));
  EXPECT_GE(v("fpf_loaded_hi"), v("fpf_loaded"));
  EXPECT_EQ(row[col(res, "ci_source")], "carriers");
  // the result document says the same
  EXPECT_DOUBLE_EQ(out.result["fpf_loaded"].get<double>(), v("fpf_loaded"));
  EXPECT_TRUE(all_finite(out.result));
}

TEST(DispersionStage, OutOfDomainCollisionsAreCountedAndWarned) {
  const auto data = read_inhaler(inhaler_task(12));
  const auto out = join_output(data, one_surface(), JoinSettings{});
  // count by hand: v = 3 + 2k + 0.5 i > 20 or theta = 10 + 8k < 15 (k = 1)
  std::int64_t expected = 0;
  for (int i = 0; i < 12; ++i)
    for (int k = 1; k <= i + 1; ++k)
      expected += (3.0 + 2.0 * k + 0.5 * i > 20 || 10.0 + 8.0 * ((k - 1) % 10) < 15) ? 1 : 0;
  EXPECT_EQ(out.result["n_out_of_domain"].get<std::int64_t>(), expected);
  ASSERT_FALSE(out.warnings.empty());
  EXPECT_NE(out.warnings[0].find("outside the surfaces' fitted"), std::string::npos);
}

TEST(DispersionStage, CarrierCollisionsParameter) {
  const auto data = read_inhaler(inhaler_task(6));
  JoinSettings s;
  s.bootstrap_samples = 0;
  s.join.count_carrier_collisions = true;
  const auto out = join_output(data, one_surface(), s);
  EXPECT_EQ(out.result["n_collisions"].get<int>(), 6 * 7 / 2 + 6);
  EXPECT_TRUE(out.result["ci"]["intervals"]["fpf_loaded"][0].is_null());
}

TEST(DispersionStage, DeterministicGivenTheSeed) {
  const auto data = read_inhaler(inhaler_task(30));
  JoinSettings s;
  s.bootstrap_samples = 100;
  const auto a = join_output(data, one_surface(), s);
  const auto b = join_output(data, one_surface(), s);
  EXPECT_EQ(a.result.dump(), b.result.dump());
  EXPECT_EQ(a.tables.at("dispersion_result").data.dump(), b.tables.at("dispersion_result").data.dump());
}

TEST(DispersionStage, BadRowsNameTableRowAndColumn) {
  auto up = inhaler_task(3);
  up.tables["inhaler_collision"].data[2][5] = "fast";
  try {
    read_inhaler(up);
    FAIL() << "no error";
  } catch (const StageError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("inhaler_collision row 3 column impact_velocity_m_s"), std::string::npos) << m;
  }
  up = inhaler_task(3);
  up.tables["inhaler_collision"].data[0][0] = 99;
  EXPECT_THROW(read_inhaler(up), StageError);  // carrier not in inhaler_carrier
  up = inhaler_task(3);
  up.tables["inhaler_collision"].columns[6] = "angle";
  try {
    read_inhaler(up);
    FAIL() << "no error";
  } catch (const StageError& e) {
    EXPECT_NE(std::string(e.what()).find("no column 'impact_angle_deg'"), std::string::npos) << e.what();
  }
  up = inhaler_task(3);
  up.tables.erase("inhaler_carrier");
  EXPECT_THROW(read_inhaler(up), StageError);
  up = inhaler_task(3);
  up.tables["inhaler_collision"].data[1][3] = "floor";
  EXPECT_THROW(read_inhaler(up), StageError);
  // A negative angle or one above 90 deg would be clamped into the surfaces' domain silently.
  for (double bad : {-5.0, 120.0}) {
    up = inhaler_task(3);
    up.tables["inhaler_collision"].data[2][6] = bad;
    try {
      read_inhaler(up);
      FAIL() << "no error for " << bad;
    } catch (const StageError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("row 3 column impact_angle_deg: must be in [0, 90] deg"), std::string::npos) << m;
    }
  }
}

TEST(DiameterInterpolation, ExactBetweenAndOutside) {
  DiameterInterpolation d;
  d.add(130e-6, [](double, double) { return constant(0.1, 0.2, 0.7); });
  d.add(70e-6, [](double, double) { return constant(0.3, 0.4, 0.5); });
  EXPECT_THROW(d.add(70e-6, nullptr), StageError);
  bool ex = true;
  EXPECT_DOUBLE_EQ(d.eval(1, 1, 70e-6, &ex).fpf_loaded, 0.3);
  EXPECT_FALSE(ex);
  // 100 um: halfway
  const auto mid = d.eval(1, 1, 100e-6, &ex);
  EXPECT_FALSE(ex);
  EXPECT_NEAR(mid.fpf_loaded, 0.2, 1e-15);
  EXPECT_NEAR(mid.rpf_loaded, 0.6, 1e-15);
  EXPECT_NEAR(mid.aerosol_fraction + mid.rpf_loaded + mid.dpf_loaded, 1.0, 1e-15);
  // 85 um: a quarter of the way
  EXPECT_NEAR(d.eval(1, 1, 85e-6).fpf_loaded, 0.3 - 0.25 * 0.2, 1e-15);
  // outside: nearest, flagged
  EXPECT_DOUBLE_EQ(d.eval(1, 1, 200e-6, &ex).fpf_loaded, 0.1);
  EXPECT_TRUE(ex);
  EXPECT_DOUBLE_EQ(d.eval(1, 1, 20e-6, &ex).fpf_loaded, 0.3);
  EXPECT_TRUE(ex);
}

TEST(DispersionStage, PolydisperseCarriersInterpolateAndWeightByLoad) {
  // carriers of 70 and 130 um against surfaces at 70 and 130 um, plus one at 100 um interpolated
  auto up = inhaler_task(3);
  up.params["carrier"].erase("diameter");
  auto& rows = up.tables["inhaler_carrier"].data;
  rows[0][1] = 70.0;
  rows[1][1] = 100.0;
  rows[2][1] = 130.0;
  up.tables["inhaler_collision"].data = Json::array({{0, 1, 0.1, "wall", nullptr, 10.0, 45.0},
                                                     {1, 1, 0.1, "wall", nullptr, 10.0, 45.0},
                                                     {2, 1, 0.1, "wall", nullptr, 10.0, 45.0}});
  SurfaceRealisations s;
  s.fitted.add(70e-6, [](double, double) { return constant(0.3, 0.4, 0.5); });
  s.fitted.add(130e-6, [](double, double) { return constant(0.1, 0.2, 0.7); });
  JoinSettings settings;
  settings.bootstrap_samples = 0;
  const auto out = join_output(read_inhaler(up), s, settings);
  const Rows& c = out.tables.at("dispersion_carrier");
  EXPECT_NEAR(c.data[1][col(c, "fine")].get<double>(), 0.2, 1e-15);
  const double w70 = std::pow(70.0, 3), w100 = 1e6, w130 = std::pow(130.0, 3);
  EXPECT_NEAR(out.result["fpf_loaded"].get<double>(),
              (w70 * 0.3 + w100 * 0.2 + w130 * 0.1) / (w70 + w100 + w130), 1e-14);
  EXPECT_NEAR(out.result["carrier_diameter"].get<double>(),
              (w70 * 70e-6 + w100 * 100e-6 + w130 * 130e-6) / (w70 + w100 + w130), 1e-18);
  EXPECT_EQ(out.result["n_diameter_extrapolated"].get<int>(), 0);
}

}  // namespace
}  // namespace dpiflow::dispersion
