// A store that cannot be used (a directory, garbage bytes, a newer schema, an unwritable place) gives exit
// code 4 naming the file, and every refused command leaves the store's directory byte for byte as it was:
// no lock, -wal or -shm appears, nothing is changed.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <map>

#include "cli_util.hpp"
#include "store/lock.hpp"
#include "store/store.hpp"

namespace dpiflow::testing {
namespace {

namespace fs = std::filesystem;

const char* kWorkflow = R"(campaign: env
store: env.sqlite
tasks:
  a:
    stage: noop
    executor: inline
    sweep: {x: [1, 2]}
)";

// Every file and directory under `dir` (relative name -> content; directories end in '/').
using Snapshot = std::map<std::string, std::string>;
Snapshot snapshot(const std::string& dir) {
  Snapshot s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const auto name = fs::relative(e.path(), dir).string();
    if (e.is_directory())
      s[name + "/"] = "";
    else
      s[name] = slurp_file(e.path().string());
  }
  return s;
}

std::string describe(const Snapshot& s) {
  std::string out;
  for (const auto& [name, content] : s)
    out += "  " + name + " " + std::to_string(content.size()) + " bytes, hash " +
           std::to_string(std::hash<std::string>()(content)) + "\n";
  return out;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Runs `args` and expects exit `code`, `fragment` on stderr and `dir` unchanged byte for byte.
void expect_refused(const std::string& dir, const std::vector<std::string>& args, int code,
                    const std::string& fragment) {
  std::string cmd;
  for (const auto& a : args) cmd += a + " ";
  SCOPED_TRACE("dpiflow " + cmd);
  const Snapshot before = snapshot(dir);
  const auto r = dpiflow(args, dir);
  EXPECT_EQ(r.code, code) << r.out << r.err;
  EXPECT_TRUE(has(r.err, fragment)) << "expected '" << fragment << "' in: " << r.err;
  const Snapshot after = snapshot(dir);
  EXPECT_TRUE(before == after) << "before:\n" << describe(before) << "after:\n" << describe(after);
}

// A real store of two noop tasks, closed cleanly (no -wal, no -shm left).
std::string make_store(const ScratchDir& d) {
  const auto wf = d.file("wf.yaml", kWorkflow);
  const auto r = dpiflow({"run", wf});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  return d.path + "/env.sqlite";
}

void set_user_version(const std::string& store, int v) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(store.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  const std::string sql = "PRAGMA user_version = " + std::to_string(v);
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
  EXPECT_EQ(sqlite3_wal_checkpoint_v2(db, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr), SQLITE_OK);
  EXPECT_EQ(sqlite3_close(db), SQLITE_OK);  // the last connection: removes -wal and -shm
  ASSERT_FALSE(fs::exists(store + "-wal"));
  ASSERT_FALSE(fs::exists(store + "-shm"));
}

TEST(CliStoreEnv, GarbageFileIsRefusedWithExit4AndNothingCreated) {
  ScratchDir d;
  d.file("wf.yaml", kWorkflow);
  std::string junk;
  for (int i = 0; i < 20; ++i) junk += "these bytes are not a database\n";
  const auto store = d.file("env.sqlite", junk);
  const std::string what = "not an SQLite database";
  expect_refused(d.path, {"run", "wf.yaml"}, 4, "env.sqlite is not a dpiflow store");
  expect_refused(d.path, {"plan", "wf.yaml"}, 4, what);
  expect_refused(d.path, {"gc", "--store", store}, 4, what);
  expect_refused(d.path, {"status", "--store", store}, 4, what);
  expect_refused(d.path, {"sql", "--store", store, "SELECT 1"}, 4, what);
  d.file("short.sqlite", "SQLite");  // shorter than a header
  expect_refused(d.path, {"query", "--store", d.path + "/short.sqlite"}, 4, what);
}

TEST(CliStoreEnv, DirectoryIsRefusedWithExit4) {
  ScratchDir d;
  d.file("wf.yaml", kWorkflow);
  fs::create_directories(d.path + "/env.sqlite");
  const std::string what = "env.sqlite is a directory";
  expect_refused(d.path, {"run", "wf.yaml"}, 4, what);
  expect_refused(d.path, {"plan", "wf.yaml"}, 4, what);
  expect_refused(d.path, {"gc", "-w", "wf.yaml"}, 4, what);
  expect_refused(d.path, {"status", "-w", "wf.yaml"}, 4, what);
  expect_refused(d.path, {"query", "-w", "wf.yaml"}, 4, what);
  expect_refused(d.path, {"report", "-w", "wf.yaml", "--no-plots"}, 4, what);
}

TEST(CliStoreEnv, NewerSchemaIsRefusedByEveryCommandNamingBothVersions) {
  ScratchDir d;
  const auto store = make_store(d);
  set_user_version(store, 99);
  const std::string what =
      "has schema version 99, newer than this dpiflow's (" + std::to_string(store::schema_version()) + ")";
  expect_refused(d.path, {"run", "wf.yaml"}, 4, "env.sqlite " + what);
  expect_refused(d.path, {"plan", "wf.yaml"}, 4, what);
  expect_refused(d.path, {"gc", "-w", "wf.yaml"}, 4, what);
  expect_refused(d.path, {"status", "-w", "wf.yaml"}, 4, what);
  expect_refused(d.path, {"query", "-w", "wf.yaml"}, 4, what);
  expect_refused(d.path, {"query", "--store", store, "impact"}, 4, what);
  expect_refused(d.path, {"show", "--store", store, "0"}, 4, what);
  expect_refused(d.path, {"export", "--store", store, "impact"}, 4, what);
  expect_refused(d.path, {"sql", "--store", store, "SELECT count(*) FROM task"}, 4, what);
  expect_refused(d.path, {"report", "-w", "wf.yaml", "--no-plots"}, 4, what);
}

TEST(CliStoreEnv, ForeignSqliteFileIsRefusedBeforeTheLockIsTaken) {
  ScratchDir d;
  d.file("wf.yaml", kWorkflow);
  const auto store = d.path + "/env.sqlite";
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(store.c_str(), &db), SQLITE_OK);
    EXPECT_EQ(sqlite3_exec(db, "CREATE TABLE t(x)", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  const std::string what = "is an SQLite database but not a dpiflow store";
  expect_refused(d.path, {"run", "wf.yaml"}, 4, what);
  expect_refused(d.path, {"sql", "--store", store, "SELECT 1"}, 4, what);
}

TEST(CliStoreEnv, StoreBelowAFileIsRefusedWithExit4AndNothingCreated) {
  ScratchDir d;
  d.file("blocker", "a file where a directory should be\n");
  d.file("wf.yaml", "campaign: env\nstore: blocker/sub/env.sqlite\ntasks:\n  a:\n    stage: noop\n");
  expect_refused(d.path, {"run", "wf.yaml"}, 4, "blocker is not a directory");
  expect_refused(d.path, {"gc", "--store", d.path + "/blocker/env.sqlite"}, 2, "no store at");
}

TEST(CliStoreEnv, StoreInAReadOnlyDirectoryIsRefusedWithExit4) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into read-only directories";
  ScratchDir d;
  fs::create_directories(d.path + "/ro");
  d.file("wf.yaml", "campaign: env\nstore: ro/env.sqlite\ntasks:\n  a:\n    stage: noop\n");
  fs::permissions(d.path + "/ro", fs::perms::owner_read | fs::perms::owner_exec);
  expect_refused(d.path, {"run", "wf.yaml"}, 4, "cannot create store");
  fs::permissions(d.path + "/ro", fs::perms::owner_all);
}

TEST(CliStoreEnv, SqlTimeLimitStopsARunawayStatementWithExit2) {
  ScratchDir d;
  const auto store = make_store(d);
  const std::string forever =
      "WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c) SELECT count(*) FROM c";
  const auto t0 = std::chrono::steady_clock::now();
  expect_refused(d.path, {"sql", "--store", store, "--timeout", "0.5", forever}, 2,
                 "stopped at the time limit of 0.5 s (--timeout SECONDS");
  // stopped by the limit, not by anything else: well under the 60 s default
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
  // the same statement with a bound finishes; a limit is not a cap on ordinary statements
  const auto ok =
      dpiflow({"sql", "--store", store, "--timeout", "0.5", "--format", "csv",
               "WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c WHERE x < 10) SELECT count(*) "
               "FROM c"});
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(has(ok.out, "\n10")) << ok.out;
  const auto q = dpiflow({"query", "--store", store, "impact", "--timeout", "0.5", "--format", "csv"});
  EXPECT_EQ(q.code, 0) << q.err;
  for (const char* huge : {"1e300", "inf"}) {  // no overflow of the deadline
    const auto h = dpiflow({"sql", "--store", store, "--timeout", huge, "SELECT 1"});
    EXPECT_EQ(h.code, 0) << huge << ": " << h.err;
  }
  expect_refused(d.path, {"sql", "--store", store, "--timeout", "-1", "SELECT 1"}, 2, "--timeout");
  expect_refused(d.path, {"query", "--store", store, "impact", "--timeout", "-1"}, 2, "--timeout");
}

TEST(CliStoreEnv, NegativeLimitIsRefusedWithExit2) {
  ScratchDir d;
  const auto store = make_store(d);
  expect_refused(d.path, {"query", "--store", store, "impact", "--limit", "-1"}, 2, "--limit");
  const auto zero = dpiflow({"query", "--store", store, "impact", "--limit", "0", "--format", "csv"});
  EXPECT_EQ(zero.code, 0) << zero.err;
}

TEST(CliStoreEnv, ARunRefusedBecauseTheStoreIsLockedChangesNothing) {
  ScratchDir d;
  const auto store = make_store(d);
  store::CoordinatorLock held(store + ".lock", store);  // as a running coordinator holds it
  expect_refused(d.path, {"run", "wf.yaml"}, 3, "env.sqlite is in use by ");
  expect_refused(d.path, {"gc", "--store", store}, 3, " is in use by ");
}

TEST(CliStoreEnv, ReadOnlyCommandsLeaveNoWalOrShmBehind) {
  ScratchDir d;
  const auto store = make_store(d);
  const Snapshot before = snapshot(d.path);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"sql", "--store", store, "SELECT count(*) FROM task"},
        {"query", "--store", store, "impact"},
        {"status", "--store", store},
        {"plan", "wf.yaml"}}) {
    const auto r = dpiflow(args, d.path);
    EXPECT_EQ(r.code, 0) << args[0] << ": " << r.err;
  }
  const Snapshot after = snapshot(d.path);
  EXPECT_TRUE(before == after) << "before:\n" << describe(before) << "after:\n" << describe(after);
}

}  // namespace
}  // namespace dpiflow::testing
