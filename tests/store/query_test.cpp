// Views, the query layer (validation, bound values), read-only SQL and the output formats.
#include <fstream>
#include <sstream>

#include "store/query.hpp"
#include "store_fixture.hpp"

namespace dpiflow::store::testing {
namespace {

class QueryTest : public TwoCampaignStoreTest {
 protected:
  void SetUp() override {
    seed([](std::vector<FinishedTask>& batch) {
      batch[1].output.tables["fake_result"].data[0][2] = "it's; DROP TABLE task; --";
    });
  }
};

TEST_F(QueryTest, ViewsExposeParamsWithUnitScalingAndCostColumns) {
  Reader r(path);
  EXPECT_EQ(r.views(), (std::vector<std::string>{"fake", "fake_ts"}));
  EXPECT_EQ(r.columns_of("fake"),
            (std::vector<std::string>{"key", "velocity_m_s", "angle_deg", "carrier_diameter_um", "score", "n",
                                      "label", "wall_s", "cpu_s", "peak_rss_mb"}));
  auto t =
      r.sql("SELECT velocity_m_s, angle_deg, carrier_diameter_um, score, wall_s FROM fake WHERE key = '" +
            fake_key(2) + "'");
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_DOUBLE_EQ(t.rows[0][0].get<double>(), 15.0);
  EXPECT_NEAR(t.rows[0][1].get<double>(), 1.0 * 180.0 / M_PI, 1e-12);  // 1 rad in degrees
  EXPECT_NEAR(t.rows[0][2].get<double>(), 70.0, 1e-9);                 // 7e-5 m in um
  EXPECT_DOUBLE_EQ(t.rows[0][3].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(t.rows[0][4].get<double>(), 1.5);
  EXPECT_EQ(r.columns_of("fake_ts"), (std::vector<std::string>{"key", "velocity_m_s", "t_s", "v"}));
  EXPECT_EQ(r.sql("SELECT count(*) FROM fake_ts").rows[0][0], 4 * 3 + 1);  // 4 tasks of 3 rows, one of 1
}

TEST_F(QueryTest, QueryFiltersOrdersAndLimits) {
  Reader r(path);
  ViewQuery q;
  q.view = "fake";
  q.where = {"velocity_m_s >= 10", "carrier_diameter_um < 80"};
  q.columns = {"velocity_m_s", "score"};
  q.order = {"velocity_m_s desc"};
  auto t = r.query(q);
  EXPECT_EQ(t.columns, (std::vector<std::string>{"velocity_m_s", "score"}));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0][0], 20.0);
  EXPECT_EQ(t.rows[1][0], 15.0);
  q.limit = 1;
  EXPECT_EQ(r.query(q).rows.size(), 1u);

  ViewQuery like;
  like.view = "fake";
  like.where = {"label ~ it%"};
  EXPECT_EQ(r.query(like).rows.size(), 1u);
  ViewQuery ne;
  ne.view = "fake";
  ne.where = {"label != ok"};
  EXPECT_EQ(r.query(ne).rows.size(), 1u);

  ViewQuery camp;
  camp.view = "fake";
  EXPECT_EQ(r.query(camp).rows.size(), 5u);
  camp.campaign = "c";
  EXPECT_EQ(r.query(camp).rows.size(), 4u);
  camp.campaign = "otherr";
  try {
    r.query(camp);
    FAIL();
  } catch (const QueryError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'other'"), std::string::npos) << e.what();
  }
}

TEST_F(QueryTest, UnknownViewAndColumnsAreErrorsWithHints) {
  Reader r(path);
  ViewQuery q;
  q.view = "fak";
  try {
    r.query(q);
    FAIL();
  } catch (const QueryError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'fake'"), std::string::npos) << e.what();
  }
  q.view = "fake";
  q.where = {"velocity_ms > 3"};
  try {
    r.query(q);
    FAIL();
  } catch (const QueryError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'velocity_m_s'"), std::string::npos) << e.what();
  }
  q.where = {};
  q.columns = {"score", "key; DROP TABLE task"};
  EXPECT_THROW(r.query(q), QueryError);
  q.columns = {};
  q.order = {"score sideways"};
  EXPECT_THROW(r.query(q), QueryError);
  q.order = {"\"score\""};
  EXPECT_THROW(r.query(q), QueryError);
  q.order = {};
  q.where = {"score"};
  EXPECT_THROW(r.query(q), QueryError);
  q.where = {"score =="};
  EXPECT_THROW(r.query(q), QueryError);
  q.where = {"= 3"};
  EXPECT_THROW(r.query(q), QueryError);
  q.where = {};
  q.view = "task";  // a table, not a view
  EXPECT_THROW(r.query(q), QueryError);
}

TEST_F(QueryTest, InjectionInAValueStaysAValue) {
  Reader r(path);
  ViewQuery q;
  q.view = "fake";
  // a second condition written into the value is refused (one condition per --where) ...
  q.where = {"label = x' OR '1'='1"};
  EXPECT_THROW(r.query(q), QueryError);
  q.where = {"label = 1 OR 1=1"};
  EXPECT_THROW(r.query(q), QueryError);
  // ... and quoted, it is text to compare with
  q.where = {"label = \"x' OR '1'='1\""};
  EXPECT_EQ(r.query(q).rows.size(), 0u);
  q.where = {"label = it's; DROP TABLE task; --"};
  auto t = r.query(q);
  ASSERT_EQ(t.rows.size(), 1u);  // the exact stored text matches, as a value
  EXPECT_EQ(count("SELECT count(*) FROM task"), 5);
}

TEST_F(QueryTest, ParseWhereTypesValues) {
  EXPECT_EQ(parse_where("n = 3").value, 3);
  EXPECT_TRUE(parse_where("n = 3").value.is_number_integer());
  EXPECT_EQ(parse_where("x<=1e-3").value, 1e-3);
  EXPECT_EQ(parse_where("x<=1e-3").op, "<=");
  EXPECT_EQ(parse_where("label = '42'").value, "42");  // quoted: text
  EXPECT_EQ(parse_where("label ~ %abc%").op, "~");
  EXPECT_TRUE(parse_where("label = null").value.is_null());
  EXPECT_THROW(parse_where("label < null"), QueryError);
  // a second condition inside one --where is refused, not compared as text
  EXPECT_THROW(parse_where("rule = 'adaptive' AND v = 15"), QueryError);
  EXPECT_THROW(parse_where("v = 15 and rule = x"), QueryError);
  EXPECT_THROW(parse_where("v = 15 OR 1"), QueryError);
  EXPECT_EQ(parse_where("label = 'salt and pepper'").value, "salt and pepper");  // quoted: text
  EXPECT_EQ(parse_where("label = android").value, "android");
  Reader r(path);
  ViewQuery q;
  q.view = "fake";
  q.where = {"wall_s != null"};
  EXPECT_EQ(r.query(q).rows.size(), 5u);
}

TEST_F(QueryTest, ReadOnlySqlRefusesEveryWrite) {
  Reader r(path);
  const std::vector<std::string> refused = {
      "INSERT INTO task(key, stage, version, params, created) VALUES ('a', 'b', 'c', '{}', 1)",
      "UPDATE task SET stage = 'x'",
      "DELETE FROM result",
      "DROP TABLE task",
      "CREATE TABLE x(y)",
      "CREATE TEMP TABLE x(y)",
      "ATTACH DATABASE '" + dir + "/evil.sqlite' AS evil",
      "DETACH DATABASE main",
      "PRAGMA writable_schema = 1",
      "UPDATE sqlite_master SET sql = 'x'",
      "DELETE FROM sqlite_schema",
      "PRAGMA user_version = 7",
      "PRAGMA journal_mode = DELETE",
      "PRAGMA query_only = 0",
      "SELECT 1; DELETE FROM task",
      "SELECT 1; SELECT 2",
      "BEGIN",
      "VACUUM",
      "REINDEX",
      "ANALYZE",
      "WITH x AS (SELECT 1) INSERT INTO campaign SELECT 'a', 'b', 1, 1 FROM x",
      "SELECT load_extension('/tmp/x')",
  };
  for (const auto& s : refused) {
    EXPECT_THROW(r.sql(s), QueryError) << s;
  }
  EXPECT_FALSE(fs::exists(dir + "/evil.sqlite"));
  EXPECT_EQ(count("SELECT count(*) FROM task"), 5);
  EXPECT_EQ(count("SELECT count(*) FROM result"), 5);
  EXPECT_EQ(count("PRAGMA user_version"), schema_version());
  EXPECT_EQ(integrity(), "ok");
  try {
    r.sql("PRAGMA writable_schema = 1");
  } catch (const QueryError& e) {
    EXPECT_NE(std::string(e.what()).find("refused"), std::string::npos) << e.what();
  }
  // Reading works, including reporting pragmas and a trailing comment.
  EXPECT_EQ(r.sql("SELECT count(*) FROM task -- all of them").rows[0][0], 5);
  EXPECT_EQ(r.sql("PRAGMA user_version").rows[0][0], schema_version());
  EXPECT_FALSE(r.sql("PRAGMA table_info(task)").rows.empty());
  EXPECT_EQ(r.sql("WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < 5) "
                  "SELECT sum(i) FROM n")
                .rows[0][0],
            15);
  EXPECT_THROW(r.sql("SELEC 1"), QueryError);
  EXPECT_THROW(r.sql("   "), QueryError);
}

TEST_F(QueryTest, ShowGivesProvenanceByPrefix) {
  Reader r(path);
  auto doc = r.show(fake_key(1).substr(0, 10));
  EXPECT_EQ(doc["key"], fake_key(1));
  EXPECT_EQ(doc["stage"], "fake");
  EXPECT_EQ(doc["params"]["velocity"], 10.0);
  EXPECT_EQ(doc["campaigns"][0]["campaign"], "c");
  EXPECT_EQ(doc["attempts"].size(), 1u);
  EXPECT_EQ(doc["attempts"][0]["status"], "ok");
  EXPECT_EQ(doc["attempts"][0]["host"], "testhost");
  EXPECT_EQ(doc["result"]["score"], 0.1);
  EXPECT_EQ(doc["rows"]["fake_series"], 3);
  EXPECT_EQ(doc["rows"]["fake_result"], 1);
  EXPECT_TRUE(doc["artefacts"].is_null());
  EXPECT_THROW(r.show("zz"), QueryError);
  EXPECT_THROW(r.show("ffffffffffffffff0"), QueryError);  // no such task
  EXPECT_THROW(r.show(""), QueryError);
}

TEST_F(QueryTest, ShowRefusesAnAmbiguousPrefix) {
  // 17 tasks: at least two share their first hex digit.
  std::vector<TaskSpec> tasks;
  for (int i = 0; i < 17; ++i) tasks.push_back(fake_task(200 + i, i, 0, 1e-4));
  {
    auto s = coordinator();
    s->register_campaign(fake_workflow("many", tasks));
  }
  std::map<char, int> first;
  for (const auto& t : tasks) ++first[t.key[0]];
  char shared = 0;
  for (auto& [c, n] : first)
    if (n > 1) shared = c;
  ASSERT_NE(shared, 0);
  Reader r(path);
  try {
    r.show(std::string(1, shared));
    FAIL();
  } catch (const QueryError& e) {
    EXPECT_NE(std::string(e.what()).find("ambiguous"), std::string::npos) << e.what();
  }
}

TEST_F(QueryTest, FormatsTableCsvJson) {
  Table t;
  t.columns = {"name", "x", "n"};
  t.rows = {{Json("a,b \"q\""), Json(0.1), Json(3)}, {Json(nullptr), Json(1e-7), Json(-1)}};
  std::ostringstream csv;
  write_table(t, Format::Csv, csv);
  EXPECT_EQ(csv.str(), "name,x,n\r\n\"a,b \"\"q\"\"\",0.1,3\r\n,1e-07,-1\r\n");
  std::ostringstream js;
  write_table(t, Format::Json, js);
  auto back = Json::parse(js.str());
  EXPECT_EQ(back[0]["name"], "a,b \"q\"");
  EXPECT_TRUE(back[1]["name"].is_null());
  EXPECT_EQ(back[1]["x"], 1e-7);
  EXPECT_LT(js.str().find("\"name\""), js.str().find("\"x\""));  // column order kept
  std::ostringstream tab;
  write_table(t, Format::Table, tab);
  EXPECT_NE(tab.str().find("(2 rows)"), std::string::npos);
  EXPECT_THROW(parse_format("xml"), QueryError);
}

TEST_F(QueryTest, AtomicWriteReplacesWholeFile) {
  const std::string out = dir + "/out.csv";
  std::ofstream(out) << "old content that is longer than the new one";
  write_file_atomic(out, "new\n");
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "new\n");
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".out.csv.tmp"), std::string::npos);  // no temporary left
  EXPECT_THROW(write_file_atomic(dir + "/no/such/dir/x.csv", "x"), QueryError);
}

TEST_F(QueryTest, ReaderNeedsAStore) {
  EXPECT_THROW(Reader(dir + "/nope.sqlite"), QueryError);
  const std::string other = dir + "/other.sqlite";
  {
    sql::Db db(other, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    db.exec("CREATE TABLE t(x)");
  }
  // not the user's query but the file: StoreUnusable (exit code 4), not QueryError (2)
  EXPECT_THROW(Reader{other}, StoreUnusable);
  EXPECT_THROW(Reader{dir}, StoreUnusable);  // a directory
}

}  // namespace
}  // namespace dpiflow::store::testing
