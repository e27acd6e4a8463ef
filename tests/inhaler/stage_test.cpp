// The `inhaler` stage through its declaration: schema, normalisation, checks, run -> tables per the contract.
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "engine/core/registry.hpp"
#include "stages/inhaler/inhaler_stage.hpp"
#include "stages/inhaler/register.hpp"

using namespace dpiflow;

namespace {
const StageSpec& spec() {
  static StageRegistry reg;
  static bool done = false;
  if (!done) {
    register_inhaler_stages(reg);
    done = true;
  }
  return *reg.find("inhaler");
}
int col(const Rows& r, const std::string& name) {
  for (std::size_t i = 0; i < r.columns.size(); ++i)
    if (r.columns[i] == name) return static_cast<int>(i);
  ADD_FAILURE() << "column " << name << " missing";
  return 0;
}
}  // namespace

TEST(InhalerStage, DeclaresTablesAndViewsOfTheContract) {
  const auto& s = spec();
  EXPECT_EQ(s.name, "inhaler");
  std::map<std::string, std::set<std::string>> cols;
  for (const auto& t : s.tables)
    for (const auto& c : t.columns) cols[t.name].insert(c.name);
  for (const char* c :
       {"carrier", "k", "t_s", "partner", "partner_id", "region", "x_m", "y_m", "z_m", "vn_m_s", "vt_m_s",
        "impact_velocity_m_s", "impact_angle_deg", "energy_j", "energy_normal_j", "carrier_diameter_um"})
    EXPECT_TRUE(cols["inhaler_collision"].count(c)) << c;
  for (const char* c : {"carrier", "carrier_diameter_um", "exit_time_s", "retained", "n_impacts"})
    EXPECT_TRUE(cols["inhaler_carrier"].count(c)) << c;
  for (const char* c : {"duration_s", "slip_m", "dissipated_j"})
    EXPECT_TRUE(cols["inhaler_contact"].count(c)) << c;
  std::set<std::string> views;
  for (const auto& v : s.views) {
    views.insert(v.name);
    std::set<std::string> pc;
    for (const auto& p : v.params) pc.insert(p.name);
    EXPECT_TRUE(pc.count("inlet_velocity_m_s") && pc.count("flow_rate_l_min")) << v.name;
  }
  EXPECT_EQ(views, (std::set<std::string>{"collision", "carrier_exit", "enduring_contact"}));
}

TEST(InhalerStage, NormalizeTiesFlowRateAndInletVelocity) {
  std::vector<Diagnostic> probs;
  auto p = spec().normalize(Json{{"inlet_velocity", 0.0}, {"flow_rate", 83.0 / 60000}}, probs);
  EXPECT_TRUE(probs.empty());
  EXPECT_NEAR(p["inlet_velocity"].get<double>(), 83.0 / 60000 / 46e-6, 1e-9);
  p = spec().normalize(Json{{"inlet_velocity", 0.0}, {"flow_rate", 0.0}}, probs);
  EXPECT_DOUBLE_EQ(p["inlet_velocity"].get<double>(), 40.0);
  EXPECT_NEAR(p["flow_rate"].get<double>() * 60000, 110.4, 1e-9);
  const auto again = spec().normalize(p, probs);  // idempotent
  EXPECT_EQ(again, p);
  EXPECT_TRUE(probs.empty());
  spec().normalize(Json{{"inlet_velocity", 30.0}, {"flow_rate", 0.002}}, probs);
  ASSERT_EQ(probs.size(), 1u);
  EXPECT_EQ(probs[0].path, "flow_rate");
}

TEST(InhalerStage, CheckNamesTheOffendingKey) {
  std::vector<Diagnostic> probs;
  spec().check(Json{{"geometry", {{"capsule_length", 0.019}}}}, probs);
  ASSERT_EQ(probs.size(), 1u);
  EXPECT_EQ(probs[0].path, "geometry");
  EXPECT_NE(probs[0].message.find("capsule"), std::string::npos);
  probs.clear();
  spec().check(Json{{"flow", {{"model", "lattice"}}}}, probs);
  ASSERT_EQ(probs.size(), 1u);
  EXPECT_EQ(probs[0].path, "flow.lattice_file");
  probs.clear();
  spec().check(Json{{"carrier", {{"diameter", 1.2e-3}}}}, probs);
  ASSERT_EQ(probs.size(), 1u);
  EXPECT_EQ(probs[0].path, "carrier.diameter");
}

TEST(InhalerStage, RunReturnsConsistentTables) {
  StageInput in;
  in.stage = "inhaler";
  in.params = {{"seed", 3},
               {"inlet_velocity", 40.0},
               {"carrier", {{"count", 8}, {"distribution", "uniform"}}},
               {"end_time", 0.1},
               {"injection", {{"duration", 0.02}}}};
  StageContext ctx;
  const auto out = spec().run(in, ctx);
  EXPECT_TRUE(all_finite(out.result));
  // The collision rows are streamed through the context (a worker writes them to a row file), the others
  // returned.
  EXPECT_EQ(out.tables.count("inhaler_collision"), 0u);
  auto streamed = ctx.take_rows();
  ASSERT_EQ(streamed.size(), 1u);
  const auto& col_rows = streamed.at("inhaler_collision");
  const auto& car = out.tables.at("inhaler_carrier");
  ASSERT_EQ(car.data.size(), 8u);
  const std::size_t wall = out.result["wall_impacts"], pairs = out.result["carrier_impacts"];
  EXPECT_EQ(col_rows.data.size(), wall + 2 * pairs);
  EXPECT_GT(wall, 0u);
  // k runs 1..n_impacts in time order for every carrier
  std::map<int, int> last_k;
  std::map<int, double> last_t;
  const int ic = col(col_rows, "carrier"), ik = col(col_rows, "k"), it = col(col_rows, "t_s");
  const int ia = col(col_rows, "impact_angle_deg"), ip = col(col_rows, "partner");
  for (const auto& r : col_rows.data) {
    const int c = r[ic], k = r[ik];
    EXPECT_EQ(k, last_k[c] + 1);
    if (last_k[c]) {
      EXPECT_GE(r[it].get<double>(), last_t[c]);
    }
    last_k[c] = k;
    last_t[c] = r[it];
    EXPECT_GE(r[ia].get<double>(), 0);
    EXPECT_LE(r[ia].get<double>(), 90);
    EXPECT_TRUE(r[ip] == "wall" || r[ip] == "carrier");
  }
  const int cn = col(car, "n_impacts"), cc = col(car, "carrier"), cd = col(car, "carrier_diameter_um");
  for (const auto& r : car.data) {
    EXPECT_EQ(r[cn].get<int>(), last_k[r[cc].get<int>()]);
    EXPECT_GE(r[cd].get<double>(), 70);
    EXPECT_LE(r[cd].get<double>(), 130);
  }
  StageContext ctx2;
  const auto again = spec().run(in, ctx2);
  EXPECT_EQ(again.result, out.result);  // a pure function of its params
  EXPECT_EQ(ctx2.take_rows().at("inhaler_collision").data, col_rows.data);
}
