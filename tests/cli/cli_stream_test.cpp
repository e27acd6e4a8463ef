// Streamed rows end to end: a `rows` task streams its rows through the worker pool into the store, equal to
// the same rows returned in memory; `query --format csv/json` stream them back out.
#include <gtest/gtest.h>

#include "cli_util.hpp"
#include "engine/core/json.hpp"
#include "view_tables.hpp"

namespace dpiflow::testing {
namespace {

const char* kRows = R"(campaign: stream
store: stream.sqlite
tasks:
  streamed:
    stage: rows
    params: {rows: 25000, seed: 5}
  in_memory:
    stage: rows
    params: {rows: 25000, seed: 5, stream: false}
)";

TEST(CliStream, StreamedRowsEqualRowsReturnedInMemory) {
  ScratchDir d;
  auto wf = d.file("wf.yaml", kRows);
  auto r = dpiflow({"run", wf, "-j", "2"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const std::string store = d.path + "/stream.sqlite";
  EXPECT_EQ(sql_cell(store, "SELECT count(*) FROM rows_row"), "50000");
  EXPECT_EQ(sql_cell(store, "SELECT count(DISTINCT key) FROM rows_row"), "2");
  const std::string cols =
      "row, carrier, k, t_s, partner, partner_id, region, x_m, y_m, z_m, vn_m_s, vt_m_s, v_m_s, angle_deg, "
      "energy_j, energy_normal_j, diameter_um";
  const std::string a = "(SELECT key FROM rows_row ORDER BY key LIMIT 1)";
  const std::string b = "(SELECT key FROM rows_row ORDER BY key DESC LIMIT 1)";
  EXPECT_EQ(sql_cell(store, "SELECT count(*) FROM (SELECT " + cols + " FROM rows_row WHERE key = " + a +
                                " EXCEPT SELECT " + cols + " FROM rows_row WHERE key = " + b + ")"),
            "0");
  EXPECT_EQ(sql_cell(store, "SELECT min(row) || '-' || max(row) FROM rows_row GROUP BY key LIMIT 1"),
            "0-24999");
  EXPECT_EQ(sql_cell(store, "SELECT count(*) FROM attempt WHERE status = 'ok'"), "2");

  auto csv = dpiflow({"query", "synthetic_row", "--store", store, "--format", "csv", "--all-campaigns"});
  ASSERT_EQ(csv.code, 0) << csv.err;
  const auto lines = csv_lines(csv.out);
  ASSERT_EQ(lines.size(), 50001u);
  EXPECT_EQ(lines[0].substr(0, 4), "key,");
  auto json = dpiflow({"query", "synthetic_row", "--store", store, "--format", "json", "--where",
                       "carrier = 7", "--all-campaigns"});
  ASSERT_EQ(json.code, 0) << json.err;
  const auto doc = Json::parse(json.out);
  ASSERT_TRUE(doc.is_array());
  EXPECT_EQ(doc.size(), 50u);  // 25 rows of carrier 7 per task
  EXPECT_EQ(doc[0]["carrier"], 7);
  auto none = dpiflow({"query", "synthetic_row", "--store", store, "--format", "json", "--where",
                       "carrier = -1", "--all-campaigns"});
  ASSERT_EQ(none.code, 0) << none.err;
  EXPECT_EQ(none.out, "[]\n");
}

}  // namespace
}  // namespace dpiflow::testing
