// Shared by the store tests: a scratch directory, a small fake stage registry and a workflow builder.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

#include "engine/core/registry.hpp"
#include "engine/workflow.hpp"
#include "store/sqlite.hpp"
#include "store/store.hpp"

namespace dpiflow::store::testing {

namespace fs = std::filesystem;

// A 64-hex-digit key that looks like a sha256 (distinct prefixes for distinct i).
inline std::string fake_key(std::uint64_t i) {
  std::uint64_t z = i + 0x9e3779b97f4a7c15ull;
  std::string out;
  for (int part = 0; part < 4; ++part) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(z));
    out += buf;
  }
  return out;
}

inline StageSpec fake_stage(const std::string& name = "fake", const std::string& prefix = "fake") {
  StageSpec s;
  s.name = name;
  s.version = "1";
  s.doc = "a stage for the store tests";
  TableSpec result{prefix + "_result",
                   {{"score", ColumnType::Real, "a number"},
                    {"n", ColumnType::Integer, "a count"},
                    {"label", ColumnType::Text, "a word"}},
                   "one row per task"};
  TableSpec series{
      prefix + "_series", {{"t_s", ColumnType::Real, ""}, {"v", ColumnType::Real, ""}}, "a series"};
  s.tables = {result, series};
  ViewSpec v;
  v.name = prefix;
  v.table = prefix + "_result";
  v.params = {{"velocity_m_s", "velocity", 1.0},
              {"angle_deg", "angle", 180.0 / M_PI},
              {"carrier_diameter_um", "carrier.diameter", 1e6}};
  v.cost_columns = true;
  ViewSpec vs;
  vs.name = prefix + "_ts";
  vs.table = prefix + "_series";
  vs.params = {{"velocity_m_s", "velocity", 1.0}};
  s.views = {v, vs};
  s.run = [](const StageInput&, StageContext&) { return StageOutput{}; };
  return s;
}

inline StageRegistry fake_registry() {
  StageRegistry r;
  r.add(fake_stage());
  return r;
}

inline TaskSpec fake_task(std::uint64_t i, double velocity, double angle_rad, double diameter_m,
                          std::vector<std::string> upstream = {}) {
  TaskSpec t;
  t.key = fake_key(i);
  t.name = "fake";
  t.stage = "fake";
  t.version = "1";
  t.params = {{"velocity", velocity}, {"angle", angle_rad}, {"carrier", {{"diameter", diameter_m}}}};
  t.labels = {{"velocity", velocity}};
  t.upstream = std::move(upstream);
  for (std::size_t k = 0; k < t.upstream.size(); ++k) t.upstream_names.push_back("fake");
  return t;
}

inline Workflow fake_workflow(const std::string& campaign, std::vector<TaskSpec> tasks) {
  Workflow wf;
  wf.file = "wf-" + campaign + ".yaml";
  wf.campaign = campaign;
  wf.tasks = std::move(tasks);
  for (std::size_t i = 0; i < wf.tasks.size(); ++i) wf.index[wf.tasks[i].key] = i;
  return wf;
}

inline FinishedTask finished(const std::string& key, std::int64_t attempt, double score, int rows = 1) {
  FinishedTask f;
  f.key = key;
  f.attempt = attempt;
  f.output.result = {{"score", score}};
  Rows r;
  r.columns = {"score", "n", "label"};
  r.data = Json::array({Json::array({score, 3, "ok"})});
  f.output.tables["fake_result"] = r;
  Rows s;
  s.columns = {"t_s", "v"};
  for (int k = 0; k < rows; ++k) s.data.push_back(Json::array({0.1 * k, score * k}));
  f.output.tables["fake_series"] = s;
  f.info.executor = "inline";
  f.info.host = "testhost";
  f.info.status = AttemptStatus::Ok;
  f.info.wall_s = 1.5;
  f.info.cpu_s = 1.25;
  f.info.peak_rss_mb = 12;
  f.info.dpiflow_version = "test";
  f.info.stage_version = "1";
  return f;
}

inline AttemptInfo running_info() {
  AttemptInfo a;
  a.executor = "inline";
  a.host = "testhost";
  a.dpiflow_version = "test";
  a.stage_version = "1";
  return a;
}

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "dpiflow-store-test-XXXXXX").string();
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    ASSERT_NE(mkdtemp(buf.data()), nullptr);
    dir = buf.data();
    path = dir + "/results/test.sqlite";
    registry = fake_registry();
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::unique_ptr<Store> coordinator() { return Store::open(path, Store::Mode::Coordinator, &registry); }

  // A raw connection for checks behind the store's back.
  std::int64_t count(const std::string& sql_text) {
    sql::Db db(path, SQLITE_OPEN_READONLY);
    return db.scalar(sql_text);
  }
  std::string integrity() {
    sql::Db db(path, SQLITE_OPEN_READONLY);
    auto s = db.prepare("PRAGMA integrity_check");
    return s->step() ? s->text(0) : "";
  }

  std::string dir, path;
  StageRegistry registry;
};

// A store with two campaigns of the fake stage: "c" holds tasks 0-3 (velocity 5, 10, 15, 20 m/s; angle
// 0.5 i rad; diameters 100, 100, 70, 70 um; score 0.1 i, 3 series rows each), "other" task 50 (velocity 99,
// 100 um, score 9). `tweak` may change the finished tasks before they are ingested.
class TwoCampaignStoreTest : public StoreTest {
 protected:
  void SetUp() override { seed({}); }
  void seed(const std::function<void(std::vector<FinishedTask>&)>& tweak) {
    StoreTest::SetUp();
    auto s = coordinator();
    std::vector<TaskSpec> tasks;
    for (int i = 0; i < 4; ++i) tasks.push_back(fake_task(i, 5.0 * (i + 1), 0.5 * i, i < 2 ? 1e-4 : 7e-5));
    s->register_campaign(fake_workflow("c", tasks));
    s->register_campaign(fake_workflow("other", {fake_task(50, 99, 0, 1e-4)}));
    std::vector<FinishedTask> batch;
    for (int i = 0; i < 4; ++i) batch.push_back(finished(fake_key(i), 0, 0.1 * i, 3));
    batch.push_back(finished(fake_key(50), 0, 9));
    if (tweak) tweak(batch);
    s->ingest(batch);
  }
};

}  // namespace dpiflow::store::testing
