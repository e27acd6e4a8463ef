// Accuracy against cost (store/tradeoff.hpp): the grouping, the statistics against hand-computed values, the
// reference group, nulls, and the errors; then through a store's view.
#include <cmath>

#include "store/query.hpp"
#include "store/tradeoff.hpp"
#include "store_fixture.hpp"

namespace dpiflow::store::testing {
namespace {

// knob, response, cost: knob 1 holds three replicates, knob 2 two, knob "coarse" one
Table study() {
  Table t;
  t.columns = {"dt", "fpf", "cpu", "other"};
  t.rows = {
      {Json(2.0), Json(0.29), Json(5.0), Json("x")},      {Json(1.0), Json(0.30), Json(10.0), Json("y")},
      {Json(1.0), Json(0.28), Json(30.0), Json(nullptr)}, {Json(2.0), Json(0.27), Json(7.0), Json(1)},
      {Json(1.0), Json(0.32), Json(20.0), Json(2)},       {Json("coarse"), Json(0.5), Json(1.0), Json(3)}};
  return t;
}

std::size_t col(const Table& t, const std::string& name) {
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    if (t.columns[c] == name) return c;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// Knob `by`, one response, one cost.
TradeoffSpec spec(const std::string& by = "dt", const std::string& response = "fpf",
                  const std::string& cost = "cpu") {
  TradeoffSpec s;
  s.by = by;
  s.responses = {response};
  s.costs = {cost};
  return s;
}

TEST(Tradeoff, GroupsAndStatisticsAgainstHandComputedValues) {
  const Table t = tradeoff_table(study(), spec());
  EXPECT_EQ(t.columns, (std::vector<std::string>{"dt", "n", "reference", "mean_fpf", "sd_fpf", "delta_fpf",
                                                 "z_fpf", "median_cpu", "ratio_cpu"}));
  ASSERT_EQ(t.rows.size(), 3u);
  // numbers ascending, then strings; the first group is the reference by default
  EXPECT_EQ(t.rows[0][0], 1.0);
  EXPECT_EQ(t.rows[1][0], 2.0);
  EXPECT_EQ(t.rows[2][0], "coarse");
  EXPECT_EQ(t.rows[0][col(t, "n")], 3);
  EXPECT_EQ(t.rows[0][col(t, "reference")], 1);
  EXPECT_EQ(t.rows[1][col(t, "reference")], 0);
  // knob 1: mean 0.30, sample sd sqrt((0 + 0.02^2 + 0.02^2) / 2) = 0.02, median of 10, 30, 20 = 20
  EXPECT_NEAR(t.rows[0][col(t, "mean_fpf")].get<double>(), 0.30, 1e-15);
  EXPECT_NEAR(t.rows[0][col(t, "sd_fpf")].get<double>(), 0.02, 1e-15);
  EXPECT_NEAR(t.rows[0][col(t, "delta_fpf")].get<double>(), 0.0, 1e-15);
  EXPECT_NEAR(t.rows[0][col(t, "z_fpf")].get<double>(), 0.0, 1e-12);
  EXPECT_EQ(t.rows[0][col(t, "median_cpu")], 20.0);
  EXPECT_EQ(t.rows[0][col(t, "ratio_cpu")], 1.0);
  // knob 2: mean 0.28, sd sqrt(2 * 0.01^2) = 0.01414, delta -0.02, standard error sqrt(0.02^2/2 + 0.02^2/3),
  // median of an even count = the mean of the middle two (6), ratio 6 / 20
  EXPECT_NEAR(t.rows[1][col(t, "mean_fpf")].get<double>(), 0.28, 1e-15);
  EXPECT_NEAR(t.rows[1][col(t, "sd_fpf")].get<double>(), 0.01 * std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(t.rows[1][col(t, "delta_fpf")].get<double>(), -0.02, 1e-15);
  EXPECT_NEAR(t.rows[1][col(t, "z_fpf")].get<double>(), -0.02 / std::sqrt(0.0002 / 2 + 0.0004 / 3), 1e-12);
  EXPECT_EQ(t.rows[1][col(t, "median_cpu")], 6.0);
  EXPECT_NEAR(t.rows[1][col(t, "ratio_cpu")].get<double>(), 0.3, 1e-15);
  // one replicate: sd 0; its z uses the reference's scatter alone
  EXPECT_EQ(t.rows[2][col(t, "sd_fpf")], 0.0);
  EXPECT_NEAR(t.rows[2][col(t, "z_fpf")].get<double>(), 0.2 / std::sqrt(0.0004 / 3), 1e-9);
}

TEST(Tradeoff, ReferenceIsTheNearestNumberWithinOnePercentOrAString) {
  auto s = spec();
  s.reference = Json(2.01);
  Table t = tradeoff_table(study(), s);
  EXPECT_EQ(t.rows[1][col(t, "reference")], 1);
  EXPECT_EQ(t.rows[1][col(t, "ratio_cpu")], 1.0);
  EXPECT_NEAR(t.rows[0][col(t, "delta_fpf")].get<double>(), 0.02, 1e-15);
  s.reference = Json("coarse");
  t = tradeoff_table(study(), s);
  EXPECT_EQ(t.rows[2][col(t, "reference")], 1);
  EXPECT_TRUE(t.rows[2][col(t, "z_fpf")].is_null());  // one replicate against itself: no scatter, no z
  s.reference = Json(2.05);
  try {
    tradeoff_table(study(), s);
    FAIL() << "a reference 2.5% from every group must be refused";
  } catch (const QueryError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "no group with dt = 2.05 (within 1%); the groups are 1.0, 2.0, \"coarse\""),
              std::string::npos)
        << e.what();
  }
}

TEST(Tradeoff, NullsAreLeftOutAndZeroScatterGivesNoZ) {
  Table rows;
  rows.columns = {"k", "r", "c"};
  rows.rows = {{Json(1), Json(0.5), Json(2.0)},
               {Json(1), Json(nullptr), Json(4.0)},
               {Json(2), Json(0.7), Json(nullptr)},
               {Json(3), Json(nullptr), Json(1.0)}};
  TradeoffSpec s = spec("k", "r", "c");
  const Table t = tradeoff_table(rows, s);
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0][col(t, "n")], 2);
  EXPECT_EQ(t.rows[0][col(t, "mean_r")], 0.5);
  EXPECT_EQ(t.rows[0][col(t, "median_c")], 3.0);
  // k = 2: delta 0.2 but no scatter on either side -> z null; no cost value -> median and ratio null
  EXPECT_NEAR(t.rows[1][col(t, "delta_r")].get<double>(), 0.2, 1e-15);
  EXPECT_TRUE(t.rows[1][col(t, "z_r")].is_null());
  EXPECT_TRUE(t.rows[1][col(t, "median_c")].is_null());
  EXPECT_TRUE(t.rows[1][col(t, "ratio_c")].is_null());
  // k = 3: no response value -> its statistics are null
  EXPECT_TRUE(t.rows[2][col(t, "mean_r")].is_null());
  EXPECT_NEAR(t.rows[2][col(t, "ratio_c")].get<double>(), 1.0 / 3.0, 1e-15);
}

TEST(Tradeoff, EachPointAgainstItsOwnReference) {
  // two points (v = 10 and v = 20), each with the knob at 1 and 2; the v = 20 point lacks knob 3
  Table rows;
  rows.columns = {"v", "k", "r", "c"};
  rows.rows = {{Json(20), Json(1), Json(0.6), Json(8.0)},
               {Json(10), Json(2), Json(0.3), Json(1.0)},
               {Json(10), Json(1), Json(0.1), Json(2.0)},
               {Json(20), Json(2), Json(0.5), Json(4.0)},
               {Json(10), Json(3), Json(0.2), Json(0.5)}};
  TradeoffSpec s = spec("k", "r", "c");
  s.group = {"v"};
  const Table t = tradeoff_table(rows, s);
  EXPECT_EQ(t.columns[0], "v");
  EXPECT_EQ(t.columns[1], "k");
  ASSERT_EQ(t.rows.size(), 5u);
  // ordered by the point, then the knob; each point's first group is its reference
  const double want[5][5] = {// v, k, reference, delta_r, ratio_c
                             {10, 1, 1, 0.0, 1.0},
                             {10, 2, 0, 0.2, 0.5},
                             {10, 3, 0, 0.1, 0.25},
                             {20, 1, 1, 0.0, 1.0},
                             {20, 2, 0, -0.1, 0.5}};
  for (std::size_t i = 0; i < 5; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(t.rows[i][col(t, "v")], want[i][0]);
    EXPECT_EQ(t.rows[i][col(t, "k")], want[i][1]);
    EXPECT_EQ(t.rows[i][col(t, "reference")], want[i][2]);
    EXPECT_NEAR(t.rows[i][col(t, "delta_r")].get<double>(), want[i][3], 1e-15);
    EXPECT_NEAR(t.rows[i][col(t, "ratio_c")].get<double>(), want[i][4], 1e-15);
  }
  // a reference that one point lacks: the error names the point
  s.reference = Json(3);
  try {
    tradeoff_table(rows, s);
    FAIL() << "v = 20 has no k = 3";
  } catch (const QueryError& e) {
    EXPECT_NE(std::string(e.what()).find("no group with k = 3 (within 1%) at v = 20; the groups are 1, 2"),
              std::string::npos)
        << e.what();
  }
}

TEST(Tradeoff, AnInfiniteValueGivesNullStatisticsNotInf) {
  Table rows;
  rows.columns = {"k", "r", "c"};
  rows.rows = {{Json(1), Json(0.5), Json(1.0)},
               {Json(1), Json(0.7), Json(3.0)},
               {Json(2), Json(HUGE_VAL), Json(2.0)},
               {Json(2), Json(0.6), Json(HUGE_VAL)}};
  TradeoffSpec s = spec("k", "r", "c");
  const Table t = tradeoff_table(rows, s);
  ASSERT_EQ(t.rows.size(), 2u);
  for (const char* c : {"mean_r", "sd_r", "delta_r", "z_r"}) EXPECT_TRUE(t.rows[1][col(t, c)].is_null()) << c;
  EXPECT_TRUE(t.rows[1][col(t, "median_c")].is_null());  // the median of 2 and inf
  EXPECT_TRUE(t.rows[1][col(t, "ratio_c")].is_null());
  EXPECT_NEAR(t.rows[0][col(t, "mean_r")].get<double>(), 0.6, 1e-15);  // the finite group is untouched
}

TEST(Tradeoff, BadColumnsAreClearErrors) {
  auto expect_error = [](const TradeoffSpec& s, const std::string& what) {
    try {
      tradeoff_table(study(), s);
      FAIL() << "expected an error containing: " << what;
    } catch (const QueryError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  auto s = spec();
  s.responses = {"fpff"};
  expect_error(s, "no column 'fpff'");
  s = spec();
  s.responses = {"other"};
  expect_error(s, "column 'other' is not numeric (row 1: \"x\")");
  s = spec();
  s.by = "other";
  expect_error(s, "row 3 has no value of the knob 'other'");
  s = spec();
  s.responses.clear();
  s.costs.clear();
  expect_error(s, "no response or cost column");
}

using TradeoffStore = TwoCampaignStoreTest;

TEST_F(TradeoffStore, AViewGroupedByAParameterOfOneCampaign) {
  Reader r(path);
  ViewQuery q;
  q.view = "fake";
  q.columns = {"carrier_diameter_um", "score", "wall_s"};
  q.campaign = "c";
  const Table t = tradeoff_table(r.query(q), spec("carrier_diameter_um", "score", "wall_s"));
  ASSERT_EQ(t.rows.size(), 2u);  // 70 and 100 um; the other campaign's 100 um task (score 9) is not in it
  EXPECT_NEAR(t.rows[0][0].get<double>(), 70.0, 1e-9);
  EXPECT_EQ(t.rows[0][col(t, "n")], 2);
  EXPECT_NEAR(t.rows[0][col(t, "mean_score")].get<double>(), 0.25, 1e-12);  // tasks 2 and 3
  EXPECT_NEAR(t.rows[1][col(t, "mean_score")].get<double>(), 0.05, 1e-12);  // tasks 0 and 1
  EXPECT_NEAR(t.rows[1][col(t, "delta_score")].get<double>(), -0.2, 1e-12);
  EXPECT_FALSE(t.rows[0][col(t, "median_wall_s")].is_null());
}

}  // namespace
}  // namespace dpiflow::store::testing
