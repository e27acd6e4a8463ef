// Campaign registration, attempts, ingest validation and atomicity, artefacts, reading back.
#include <ctime>
#include <fstream>

#include "store_fixture.hpp"

namespace dpiflow::store::testing {
namespace {

class IngestTest : public StoreTest {
 protected:
  void SetUp() override {
    StoreTest::SetUp();
    store = coordinator();
    std::vector<TaskSpec> tasks;
    for (int i = 0; i < 4; ++i) tasks.push_back(fake_task(i, 5.0 * (i + 1), 0.25 * i, 1e-4));
    store->register_campaign(fake_workflow("c", tasks));
  }
  std::int64_t counts() {
    return count(
        "SELECT (SELECT count(*) FROM result) * 1000000 + (SELECT count(*) FROM fake_result) * 1000 + "
        "(SELECT count(*) FROM fake_series) + (SELECT count(*) FROM artefact) * 100000000 + "
        "(SELECT count(*) FROM attempt WHERE status = 'ok') * 10000000000");
  }
  void expect_refused(std::vector<FinishedTask> batch, const std::string& needle) {
    const auto before = counts();
    try {
      store->ingest(batch);
      ADD_FAILURE() << "ingest accepted a batch with " << needle;
    } catch (const StoreError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_EQ(counts(), before);
    EXPECT_EQ(integrity(), "ok");
  }
  std::unique_ptr<Store> store;
};

TEST_F(IngestTest, RegisterCampaignRecordsTasksMembersAndInputs) {
  auto down = fake_task(10, 1, 0, 1e-4, {fake_key(0), fake_key(1)});
  store->register_campaign(
      fake_workflow("d", {fake_task(0, 5, 0, 1e-4), fake_task(1, 10, 0.25, 1e-4), down}));
  EXPECT_EQ(count("SELECT count(*) FROM task"), 5);
  EXPECT_EQ(count("SELECT count(*) FROM campaign"), 2);
  EXPECT_EQ(count("SELECT count(*) FROM campaign_task WHERE campaign = 'd'"), 3);
  EXPECT_EQ(count("SELECT count(*) FROM task_input WHERE key = '" + down.key + "'"), 2);
  // Re-registering with fewer tasks drops the membership only.
  store->register_campaign(fake_workflow("d", {fake_task(0, 5, 0, 1e-4)}));
  EXPECT_EQ(count("SELECT count(*) FROM campaign_task WHERE campaign = 'd'"), 1);
  EXPECT_EQ(count("SELECT count(*) FROM task"), 5);
}

TEST_F(IngestTest, IngestWritesResultRowsAndAttempt) {
  auto id = store->begin_attempt(fake_key(0), running_info());
  EXPECT_EQ(count("SELECT count(*) FROM attempt WHERE status = 'running'"), 1);
  std::vector<FinishedTask> batch{finished(fake_key(0), id, 0.75, 5)};
  batch[0].output.warnings = {"dt was clamped"};
  store->ingest(batch);
  auto r = store->load(fake_key(0));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->stage, "fake");
  EXPECT_EQ(r->result["score"], 0.75);
  EXPECT_EQ(r->params["velocity"], 5.0);
  ASSERT_EQ(r->tables.count("fake_series"), 1u);
  EXPECT_EQ(r->tables["fake_series"].data.size(), 5u);
  EXPECT_EQ(r->tables["fake_series"].data[4][1], 0.75 * 4);
  EXPECT_EQ(r->tables["fake_result"].columns, (std::vector<std::string>{"score", "n", "label"}));
  EXPECT_EQ(r->tables["fake_result"].data[0][1], 3);
  EXPECT_EQ(r->tables["fake_result"].data[0][2], "ok");
  EXPECT_EQ(count("SELECT count(*) FROM attempt WHERE status = 'ok' AND wall_s = 1.5 AND cpu_s = 1.25 AND "
                  "warnings = '[\"dt was clamped\"]' AND \"end\" IS NOT NULL"),
            1);
  EXPECT_FALSE(store->load(fake_key(1)));
  EXPECT_EQ(store->done_keys({fake_key(0), fake_key(1), "nope"}),
            (std::unordered_set<std::string>{fake_key(0)}));
}

TEST_F(IngestTest, UnknownTableOrColumnIsRefusedWithNothingWritten) {
  auto a = finished(fake_key(0), 0, 1);
  auto b = finished(fake_key(1), 0, 2);
  b.output.tables["fake_reslt"] = b.output.tables["fake_result"];
  expect_refused({a, b}, "did you mean 'fake_result'");
  auto c = finished(fake_key(1), 0, 2);
  c.output.tables["fake_result"].columns[0] = "scor";
  expect_refused({a, c}, "column 'scor'");
  EXPECT_NE(store->validate(c).find("scor"), std::string::npos);
  EXPECT_EQ(store->validate(a), "");
}

TEST_F(IngestTest, NonFiniteAndMistypedValuesAreRefused) {
  auto a = finished(fake_key(0), 0, 1);
  auto nan_cell = finished(fake_key(1), 0, 2);
  nan_cell.output.tables["fake_series"].data[0][1] = std::nan("");
  expect_refused({a, nan_cell}, "non-finite");
  auto inf_result = finished(fake_key(1), 0, 2);
  inf_result.output.result["x"] = {1.0, HUGE_VAL};
  expect_refused({a, inf_result}, "non-finite");
  auto text_in_real = finished(fake_key(1), 0, 2);
  text_in_real.output.tables["fake_result"].data[0][0] = "1.5";
  expect_refused({a, text_in_real}, "expected a number");
  auto fraction_in_int = finished(fake_key(1), 0, 2);
  fraction_in_int.output.tables["fake_result"].data[0][1] = 2.5;
  expect_refused({a, fraction_in_int}, "expected an integer");
  auto short_row = finished(fake_key(1), 0, 2);
  short_row.output.tables["fake_result"].data[0] = Json::array({1.0});
  expect_refused({a, short_row}, "row 0");
  auto unregistered = finished(fake_key(99), 0, 2);
  expect_refused({a, unregistered}, "not registered");
}

TEST_F(IngestTest, FailureLateInTheBatchRollsBackEverything) {
  // Passes validation, fails inside the transaction (wrong attempt id): the whole batch rolls back.
  auto id0 = store->begin_attempt(fake_key(0), running_info());
  auto id1 = store->begin_attempt(fake_key(1), running_info());
  std::vector<FinishedTask> batch{finished(fake_key(0), id0, 1), finished(fake_key(1), id1 + 100, 2)};
  expect_refused(batch, "attempt");
  EXPECT_EQ(count("SELECT count(*) FROM attempt WHERE status = 'running'"), 2);
  // The same batch, corrected, goes in whole.
  batch[1].attempt = id1;
  store->ingest(batch);
  EXPECT_EQ(count("SELECT count(*) FROM result"), 2);
  EXPECT_EQ(count("SELECT count(*) FROM attempt WHERE status = 'ok'"), 2);
}

TEST_F(IngestTest, ArtefactsMoveInAndMoveBackOnFailure) {
  auto make_dir = [&](const std::string& name) {
    auto d = fs::path(dir) / name;
    fs::create_directories(d / "sub");
    std::ofstream(d / "sub" / "data.txt") << "payload " << name;
    return d.string();
  };
  auto a = finished(fake_key(0), 0, 1);
  a.artefact_src = make_dir("work-a");
  auto b = finished(fake_key(1), 0, 2);
  b.artefact_src = (fs::path(dir) / "does-not-exist").string();
  expect_refused({a, b}, "does not exist");
  // a's directory was moved, then moved back.
  EXPECT_TRUE(fs::exists(fs::path(a.artefact_src) / "sub" / "data.txt"));
  EXPECT_FALSE(fs::exists(fs::path(store->artefact_root()) / fake_key(0)));

  b.artefact_src = make_dir("work-b");
  std::vector<FinishedTask> ok{a, b};
  store->ingest(ok);
  EXPECT_FALSE(fs::exists(a.artefact_src));
  auto r = store->load(fake_key(1));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->artefact_dir, (fs::path(store->artefact_root()) / fake_key(1)).string());
  std::ifstream in(fs::path(r->artefact_dir) / "sub" / "data.txt");
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "payload work-b");
}

TEST_F(IngestTest, RerunReplacesResultRowsAndArtefacts) {
  std::vector<FinishedTask> first{finished(fake_key(0), 0, 1, 6)};
  store->ingest(first);
  std::vector<FinishedTask> second{finished(fake_key(0), 0, 2, 2)};
  store->ingest(second);
  auto r = store->load(fake_key(0));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->result["score"], 2.0);
  EXPECT_EQ(r->tables["fake_series"].data.size(), 2u);
  EXPECT_EQ(count("SELECT count(*) FROM fake_result"), 1);
  EXPECT_EQ(count("SELECT count(*) FROM attempt WHERE key = '" + fake_key(0) + "' AND status = 'ok'"), 2);
}

TEST_F(IngestTest, BeginAttemptsIsAllOrNothing) {
  auto ids = store->begin_attempts({{fake_key(0), running_info()}, {fake_key(1), running_info()}});
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_EQ(ids[1], ids[0] + 1);
  EXPECT_THROW(store->begin_attempts({{fake_key(2), running_info()}, {"unregistered", running_info()}}),
               StoreError);
  EXPECT_EQ(count("SELECT count(*) FROM attempt"), 2);
}

TEST_F(IngestTest, EndAttemptAndLostAttempts) {
  auto a = store->begin_attempt(fake_key(0), running_info());
  auto b = store->begin_attempt(fake_key(1), running_info());
  auto c = store->begin_attempt(fake_key(2), running_info());
  AttemptInfo failed = running_info();
  failed.status = AttemptStatus::Failed;
  failed.error = "exit status 3\nstderr tail";
  failed.wall_s = 0.5;
  store->end_attempt(a, failed);
  AttemptInfo ok = running_info();
  ok.status = AttemptStatus::Ok;
  EXPECT_THROW(store->end_attempt(b, ok), StoreError);
  EXPECT_THROW(store->end_attempt(12345, failed), StoreError);
  EXPECT_THROW(store->begin_attempt("unregistered", running_info()), StoreError);
  store.reset();  // the coordinator "dies" with b and c running

  store = coordinator();
  auto lost = store->close_lost_attempts();
  ASSERT_EQ(lost.size(), 2u);
  EXPECT_EQ(lost[0].attempt, b);
  EXPECT_EQ(lost[0].key, fake_key(1));
  EXPECT_EQ(lost[1].attempt, c);
  EXPECT_TRUE(store->close_lost_attempts().empty());
  EXPECT_EQ(count("SELECT count(*) FROM attempt WHERE status = 'lost' AND \"end\" IS NOT NULL"), 2);
  EXPECT_EQ(count("SELECT count(*) FROM attempt WHERE status = 'failed' AND error LIKE 'exit status 3%'"), 1);
}

TEST_F(IngestTest, StatusCountsPerStage) {
  auto a = store->begin_attempt(fake_key(0), running_info());
  std::vector<FinishedTask> batch{finished(fake_key(0), a, 1)};
  store->ingest(batch);
  store->begin_attempt(fake_key(1), running_info());
  auto f = store->begin_attempt(fake_key(2), running_info());
  AttemptInfo failed = running_info();
  failed.status = AttemptStatus::Timeout;
  store->end_attempt(f, failed);
  auto st = store->status("c");
  ASSERT_EQ(st.size(), 1u);
  EXPECT_EQ(st[0].stage, "fake");
  EXPECT_EQ(st[0].total, 4);
  EXPECT_EQ(st[0].done, 1);
  EXPECT_EQ(st[0].running, 1);
  EXPECT_EQ(st[0].failed, 1);
  EXPECT_EQ(st[0].pending, 1);
  EXPECT_TRUE(store->status("no-such-campaign").empty());
  // A read-only store sees the same while the coordinator is open.
  auto ro = Store::open(path, Store::Mode::ReadOnly);
  EXPECT_EQ(ro->status("")[0].running, 1);
}

// cached = stored before the campaign's latest run started (an earlier run, or another campaign); done =
// computed by the latest run. The five counts partition the tasks.
TEST_F(IngestTest, StatusTellsCachedFromDone) {
  AttemptInfo early = running_info();
  early.start_unix =
      double(std::time(nullptr)) - 3600;  // an hour ago: before the run that registered campaign c
  auto a0 = store->begin_attempt(fake_key(0), early);
  auto a1 = store->begin_attempt(fake_key(1), running_info());
  std::vector<FinishedTask> batch{finished(fake_key(0), a0, 1), finished(fake_key(1), a1, 2)};
  store->ingest(batch);
  auto st = store->status("c");
  ASSERT_EQ(st.size(), 1u);
  EXPECT_EQ(st[0].total, 4);
  EXPECT_EQ(st[0].cached, 1);
  EXPECT_EQ(st[0].done, 1);
  EXPECT_EQ(st[0].pending, 2);
  // Another campaign with the same tasks, run later: for it both results are cached ...
  std::vector<TaskSpec> tasks;
  for (int i = 0; i < 2; ++i) tasks.push_back(fake_task(i, 5.0 * (i + 1), 0.25 * i, 1e-4));
  store->register_campaign(fake_workflow("later", tasks));
  st = store->status("later");
  ASSERT_EQ(st.size(), 1u);
  EXPECT_EQ(st[0].total, 2);
  EXPECT_EQ(st[0].cached, 2);
  EXPECT_EQ(st[0].done, 0);
  // ... for campaign c, its own latest run still computed task 1
  st = store->status("c");
  EXPECT_EQ(st[0].done, 1);
  EXPECT_EQ(st[0].cached, 1);
  // over every campaign, the latest run holding a task decides: both were there before "later" started
  st = store->status("");
  EXPECT_EQ(st[0].cached, 2);
  EXPECT_EQ(st[0].done, 0);
  EXPECT_EQ(st[0].total, st[0].done + st[0].cached + st[0].running + st[0].failed + st[0].pending);
}

TEST_F(IngestTest, MedianWallAndTasksOfStage) {
  EXPECT_FALSE(store->median_wall_s("fake"));
  std::vector<FinishedTask> batch;
  for (int i = 0; i < 3; ++i) {
    batch.push_back(finished(fake_key(i), 0, i));
    batch.back().info.wall_s = 1.0 + 2.0 * i;  // 1, 3, 5
  }
  store->ingest(batch);
  EXPECT_DOUBLE_EQ(*store->median_wall_s("fake"), 3.0);
  auto all = store->tasks_of_stage("fake", true);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[1].key, fake_key(1));
  EXPECT_EQ(all[1].result["score"], 1);
  EXPECT_TRUE(all[3].result.is_null());
  EXPECT_TRUE(store->tasks_of_stage("fake", false)[0].result.is_null());
}

TEST_F(IngestTest, DoneKeysScalesToManyKeys) {
  std::vector<TaskSpec> tasks;
  std::vector<std::string> keys;
  for (int i = 0; i < 2000; ++i) {
    tasks.push_back(fake_task(100 + i, i, 0, 1e-4));
    keys.push_back(tasks.back().key);
  }
  store->register_campaign(fake_workflow("big", tasks));
  std::vector<FinishedTask> batch;
  for (int i = 0; i < 2000; i += 2) batch.push_back(finished(keys[std::size_t(i)], 0, i));
  store->ingest(batch);
  auto done = store->done_keys(keys);  // >= 256 keys: the scan path
  EXPECT_EQ(done.size(), 1000u);
  EXPECT_TRUE(done.count(keys[0]));
  EXPECT_FALSE(done.count(keys[1]));
  std::vector<std::string> few(keys.begin(), keys.begin() + 10);  // the lookup path
  EXPECT_EQ(store->done_keys(few).size(), 5u);
}

}  // namespace
}  // namespace dpiflow::store::testing
