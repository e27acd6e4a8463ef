// Schema creation, migration, pragmas, typed tables, views and their refresh policy.
#include <fstream>

#include "store_fixture.hpp"

namespace dpiflow::store::testing {
namespace {

TEST_F(StoreTest, CreatesSchemaFromNothing) {
  ASSERT_FALSE(fs::exists(path));
  {
    auto s = coordinator();
    EXPECT_TRUE(fs::exists(path));
    EXPECT_TRUE(fs::is_directory(s->artefact_root()));
    EXPECT_TRUE(fs::is_directory(s->spool_dir()));
  }
  EXPECT_EQ(count("PRAGMA user_version"), schema_version());
  for (const char* t : {"campaign", "task", "campaign_task", "task_input", "attempt", "result", "artefact",
                        "fake_result", "fake_series"}) {
    sql::Db db(path, SQLITE_OPEN_READONLY);
    auto q = db.prepare("SELECT sql FROM sqlite_schema WHERE type = 'table' AND name = ?");
    q->bind(1, t);
    ASSERT_TRUE(q->step()) << t;
    EXPECT_NE(q->text(0).find("STRICT"), std::string::npos) << t << " is not STRICT";
  }
  EXPECT_EQ(count("SELECT count(*) FROM sqlite_schema WHERE type = 'view' AND name IN ('fake', 'fake_ts')"),
            2);
  EXPECT_EQ(count("SELECT count(*) FROM sqlite_schema WHERE type = 'index' AND name = 'fake_result_by_key'"),
            1);
  EXPECT_EQ(integrity(), "ok");
}

TEST_F(StoreTest, WalModeAndPragmas) {
  auto s = coordinator();
  sql::Db db(path, SQLITE_OPEN_READONLY);
  auto q = db.prepare("PRAGMA journal_mode");
  ASSERT_TRUE(q->step());
  EXPECT_EQ(q->text(0), "wal");
}

TEST_F(StoreTest, ReopenIsIdempotent) {
  {
    auto s = coordinator();
    s->register_campaign(fake_workflow("c", {fake_task(1, 10, 0.5, 1e-4)}));
  }
  const auto schema_before = count("SELECT count(*) FROM sqlite_schema");
  for (int i = 0; i < 3; ++i) {
    auto s = coordinator();
    EXPECT_EQ(s->tasks_of_stage("fake").size(), 1u);
  }
  EXPECT_EQ(count("SELECT count(*) FROM sqlite_schema"), schema_before);
  EXPECT_EQ(count("PRAGMA user_version"), schema_version());
  EXPECT_EQ(integrity(), "ok");
}

TEST_F(StoreTest, StrictTablesRejectWrongTypes) {
  { auto s = coordinator(); }
  sql::Db db(path, SQLITE_OPEN_READWRITE);
  EXPECT_THROW(
      db.exec("INSERT INTO task(key, stage, version, params, created) VALUES ('k', 's', 'v', '{}', 'x')"),
      StoreError);
  EXPECT_THROW(
      db.exec("INSERT INTO task(key, stage, version, params, created) VALUES ('k', 's', 'v', 'no', 1)"),
      StoreError);  // params must be JSON
}

TEST_F(StoreTest, AttemptStatusIsChecked) {
  auto s = coordinator();
  s->register_campaign(fake_workflow("c", {fake_task(1, 10, 0.5, 1e-4)}));
  s.reset();
  sql::Db db(path, SQLITE_OPEN_READWRITE);
  db.exec("PRAGMA foreign_keys = ON");
  EXPECT_THROW(db.exec("INSERT INTO attempt(key, executor, host, job_id, start, status, dpiflow_version, "
                       "stage_version) VALUES ('" +
                       fake_key(1) + "', 'x', 'h', '', 1, 'exploded', 'v', '1')"),
               StoreError);
}

TEST_F(StoreTest, RefusesNewerSchemaAndForeignFiles) {
  { auto s = coordinator(); }
  {
    sql::Db db(path, SQLITE_OPEN_READWRITE);
    db.exec("PRAGMA user_version = 99");
  }
  EXPECT_THROW(coordinator(), StoreUnusable);
  EXPECT_THROW(Store::open(path, Store::Mode::ReadOnly), StoreUnusable);

  const std::string other = dir + "/other.sqlite";
  {
    sql::Db db(other, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    db.exec("CREATE TABLE t(x)");
  }
  try {
    Store::open(other, Store::Mode::Coordinator, &registry);
    FAIL() << "opened a foreign database";
  } catch (const StoreUnusable& e) {
    EXPECT_NE(std::string(e.what()).find("not a dpiflow store"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(other + ".lock")) << "refused before the lock is taken";
  try {
    Store::open(dir + "/missing.sqlite", Store::Mode::ReadOnly);
    FAIL() << "opened a missing store";
  } catch (const StoreUnusable& e) {
    FAIL() << "a missing store is the user's input, not an unusable file: " << e.what();
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("no store at"), std::string::npos) << e.what();
  }
}

// The schema version is read from the file header (bytes 60..63) before anything is created next to the
// file: neither a coordinator nor a reader leaves a lock, -wal or -shm beside a newer store.
TEST_F(StoreTest, NewerSchemaIsRefusedBeforeAnythingIsCreated) {
  { auto s = coordinator(); }
  {
    sql::Db db(path, SQLITE_OPEN_READWRITE);
    db.exec("PRAGMA user_version = 99");
  }
  fs::remove(path + ".lock");
  ASSERT_FALSE(fs::exists(path + "-wal"));
  try {
    coordinator();
    FAIL() << "opened a newer store";
  } catch (const StoreUnusable& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("schema version 99"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(" + std::to_string(schema_version()) + ")"), std::string::npos) << msg;
  }
  EXPECT_THROW(Store::open(path, Store::Mode::ReadOnly), StoreUnusable);
  EXPECT_FALSE(fs::exists(path + ".lock"));
  EXPECT_FALSE(fs::exists(path + "-wal"));
  EXPECT_FALSE(fs::exists(path + "-shm"));
}

TEST_F(StoreTest, ReadOnlyOpenLeavesNoWalOrShmBehind) {
  { auto s = coordinator(); }
  ASSERT_FALSE(fs::exists(path + "-wal"));
  {
    auto ro = Store::open(path, Store::Mode::ReadOnly);
    EXPECT_TRUE(ro->status("").empty());
    EXPECT_THROW(ro->register_campaign(fake_workflow("c", {})), StoreError);
  }
  EXPECT_FALSE(fs::exists(path + "-wal"));
  EXPECT_FALSE(fs::exists(path + "-shm"));
}

TEST_F(StoreTest, MigratesAnEmptyFile) {
  fs::create_directories(fs::path(path).parent_path());
  { std::ofstream(path).flush(); }  // a zero-byte file is an empty SQLite database
  ASSERT_EQ(fs::file_size(path), 0u);
  { auto s = coordinator(); }
  EXPECT_EQ(count("PRAGMA user_version"), schema_version());
  EXPECT_EQ(count("SELECT count(*) FROM task"), 0);
}

TEST_F(StoreTest, DeclaredColumnsAreAddedAndTypeChangesRefused) {
  { auto s = coordinator(); }
  // The stage gains a column: ALTER TABLE ADD COLUMN, and the view shows it.
  StageRegistry grown;
  auto spec = fake_stage();
  spec.tables[0].columns.push_back({"extra_j", ColumnType::Real, "new"});
  grown.add(spec);
  { auto s = Store::open(path, Store::Mode::Coordinator, &grown); }
  EXPECT_EQ(count("SELECT count(*) FROM pragma_table_info('fake_result') WHERE name = 'extra_j'"), 1);
  EXPECT_EQ(count("SELECT count(*) FROM pragma_table_info('fake') WHERE name = 'extra_j'"), 1);
  // Going back to the old declaration keeps the column (data is never dropped) but the view follows the spec.
  { auto s = coordinator(); }
  EXPECT_EQ(count("SELECT count(*) FROM pragma_table_info('fake_result') WHERE name = 'extra_j'"), 1);
  EXPECT_EQ(count("SELECT count(*) FROM pragma_table_info('fake') WHERE name = 'extra_j'"), 0);

  StageRegistry changed;
  auto bad = fake_stage();
  bad.tables[0].columns[1].type = ColumnType::Text;  // n: INTEGER -> TEXT
  changed.add(bad);
  try {
    Store::open(path, Store::Mode::Coordinator, &changed);
    FAIL() << "a column type change was accepted";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("fake_result.n"), std::string::npos) << e.what();
  }
  EXPECT_EQ(integrity(), "ok");
  // The failed refresh rolled back: the views are still there.
  EXPECT_EQ(count("SELECT count(*) FROM sqlite_schema WHERE type = 'view'"), 2);
}

TEST_F(StoreTest, BadDeclarationsAreRefused) {
  auto try_open = [&](StageSpec spec) {
    StageRegistry r;
    r.add(std::move(spec));
    fs::remove(path);
    return Store::open(path, Store::Mode::Coordinator, &r);
  };
  auto s1 = fake_stage();
  s1.tables[0].name = "task";  // a store table
  EXPECT_THROW(try_open(s1), StoreError);
  auto s2 = fake_stage();
  s2.tables[0].columns[0].name = "key";
  EXPECT_THROW(try_open(s2), StoreError);
  auto s3 = fake_stage();
  s3.tables[0].columns[0].name = "x; DROP TABLE task";
  EXPECT_THROW(try_open(s3), StoreError);
  auto s4 = fake_stage();
  s4.views[0].params[0].param_path = "velocity') --";
  EXPECT_THROW(try_open(s4), StoreError);
  auto s5 = fake_stage();
  s5.views[0].table = "nope";
  EXPECT_THROW(try_open(s5), StoreError);
  auto s6 = fake_stage();
  s6.views[0].params[0].name = "score";  // clashes with a table column
  EXPECT_THROW(try_open(s6), StoreError);
}

TEST_F(StoreTest, ViewsAreRebuiltAtEveryCoordinatorOpen) {
  { auto s = coordinator(); }
  StageRegistry r;
  auto spec = fake_stage();
  spec.views.pop_back();  // fake_ts no longer declared
  r.add(spec);
  { auto s = Store::open(path, Store::Mode::Coordinator, &r); }
  EXPECT_EQ(count("SELECT count(*) FROM sqlite_schema WHERE type = 'view' AND name = 'fake_ts'"), 0);
  EXPECT_EQ(count("SELECT count(*) FROM typed_view"), 1);
  // Its table stays with its rows.
  EXPECT_EQ(count("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = 'fake_series'"), 1);
}

}  // namespace
}  // namespace dpiflow::store::testing
