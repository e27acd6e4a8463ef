// Bad input gives exit 2 and a clear message naming file, line and key; a second coordinator exit 3 naming
// the first one's pid; every command has --help.
#include <gtest/gtest.h>

#include <filesystem>

#include "cli_util.hpp"

namespace dpiflow::testing {
namespace {

bool has(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

struct BadInput : ::testing::Test {
  ScratchDir d;
  CliResult validate_and_run(const std::string& yaml) {
    auto wf = d.file("bad.yaml", yaml);
    auto v = dpiflow({"run", wf});
    EXPECT_FALSE(std::filesystem::exists(d.path + "/b.sqlite"))
        << "nothing may run (or be created) on bad input";
    return v;
  }
};

TEST_F(BadInput, MalformedYaml) {
  auto r = validate_and_run("campaign: b\nstore: b.sqlite\ntasks:\n  a: {stage: noop\n");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "bad.yaml:")) << r.err;
}

TEST_F(BadInput, WrongUnit) {
  auto r = validate_and_run(
      "campaign: b\nstore: b.sqlite\ntasks:\n  a:\n    stage: noop\n    params: {sleep: 3 m/s}\n");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "bad.yaml:6")) << r.err;
  EXPECT_TRUE(has(r.err, "tasks.a.params.sleep")) << r.err;
}

TEST_F(BadInput, UnknownKeyWithHint) {
  auto r = validate_and_run(
      "campaign: b\nstore: b.sqlite\ntasks:\n  a:\n    stage: noop\n    params: {slep: 1 s}\n");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "bad.yaml:6")) << r.err;
  EXPECT_TRUE(has(r.err, "slep")) << r.err;
  EXPECT_TRUE(has(r.err, "sleep")) << "a did-you-mean hint: " << r.err;
}

TEST_F(BadInput, OutOfRangeValue) {
  auto r = validate_and_run(
      "campaign: b\nstore: b.sqlite\ntasks:\n  a:\n    stage: noop\n    params: {sleep: -2 s}\n");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "tasks.a.params.sleep")) << r.err;
}

TEST_F(BadInput, UnknownRerunName) {
  auto wf = d.file("ok.yaml", "campaign: b\nstore: b.sqlite\ntasks:\n  a:\n    stage: noop\n");
  auto r = dpiflow({"run", wf, "--rerun", "aa"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--rerun")) << r.err;
  EXPECT_TRUE(has(r.err, "did you mean 'a'")) << r.err;
}

TEST_F(BadInput, MissingCommandProgramIsAValidationError) {
  auto r = validate_and_run(
      "campaign: b\nstore: b.sqlite\ntasks:\n  a:\n    stage: command\n    params: {command: "
      "[no-such-prog-xyz]}\n");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "no-such-prog-xyz")) << r.err;
}

TEST(CliInput, SqlWriteIsRefused) {
  ScratchDir d;
  auto wf = d.file("ok.yaml", "campaign: w\nstore: w.sqlite\ntasks:\n  a:\n    stage: noop\n");
  ASSERT_EQ(dpiflow({"run", wf, "-q"}).code, 0);
  for (const char* sql : {"DELETE FROM task", "UPDATE result SET result = '{}'", "DROP TABLE task",
                          "ATTACH DATABASE 'x.db' AS x", "PRAGMA journal_mode=DELETE"}) {
    auto r = dpiflow({"sql", "--store", d.path + "/w.sqlite", sql});
    EXPECT_EQ(r.code, 2) << sql << ": " << r.out << r.err;
    EXPECT_FALSE(r.err.empty()) << sql;
  }
  auto n = dpiflow(
      {"sql", "--store", d.path + "/w.sqlite", "SELECT count(*) AS n FROM result", "--format", "csv"});
  EXPECT_EQ(n.code, 0) << n.err;
  EXPECT_TRUE(has(n.out, "1")) << n.out;
}

TEST(CliInput, SecondCoordinatorIsRefusedNamingTheFirst) {
  ScratchDir d;
  auto wf = d.file(
      "wf.yaml", "campaign: c\nstore: c.sqlite\ntasks:\n  a:\n    stage: noop\n    params: {sleep: 20 s}\n");
  Background first({"-q", "run", wf}, "", d.path);  // a global option first: the lock still names `run`
  // Wait until the first one holds the store (its spool exists once it started running).
  for (int i = 0; i < 200 && !std::filesystem::exists(d.path + "/c.sqlite.spool"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(first.running());
  auto t0 = std::chrono::steady_clock::now();
  auto second = dpiflow({"run", wf});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0)
      << "refuses at once";
  EXPECT_EQ(second.code, 3) << second.out << second.err;
  EXPECT_TRUE(has(second.err, "is in use by dpiflow run (pid " + std::to_string(first.pid) + " on host "))
      << "names the running process and its command: " << second.err;
  // Readers keep working during the run.
  auto st = dpiflow({"sql", "--store", d.path + "/c.sqlite", "SELECT count(*) FROM task"});
  EXPECT_EQ(st.code, 0) << st.err;
  ::kill(first.pid, SIGTERM);
  EXPECT_EQ(first.wait(10), 130);
}

TEST(CliInput, EveryCommandHasHelp) {
  auto top = dpiflow({"--help"});
  EXPECT_EQ(top.code, 0);
  for (const char* c :
       {"run", "plan", "validate", "status", "query", "sql", "show", "export", "gc", "stages"})
    EXPECT_TRUE(has(top.out, c)) << "dpiflow --help lists " << c << ":\n" << top.out;
  EXPECT_FALSE(has(top.out, "worker")) << "the internal worker command is hidden";
  for (const char* c : {"run", "plan", "validate", "status", "query", "sql", "show", "export", "gc", "stages",
                        "dem", "explain", "fit", "surface", "report", "tradeoff"}) {
    auto r = dpiflow({c, "--help"});
    if (!has(top.out, std::string(" ") + c)) continue;  // that component has not landed in this build
    EXPECT_EQ(r.code, 0) << c << ": " << r.err;
    EXPECT_TRUE(has(r.out, "Usage")) << c << ":\n" << r.out;
  }
  auto run = dpiflow({"run", "--help"});
  for (const char* opt : {"--jobs", "--rerun", "--dry-run"}) EXPECT_TRUE(has(run.out, opt)) << run.out;
}

TEST(CliInput, UnknownCommandOrOptionIsBadInput) {
  EXPECT_EQ(dpiflow({"runn"}).code, 2);
  EXPECT_EQ(dpiflow({"run", "--frobnicate", "x.yaml"}).code, 2);
  EXPECT_EQ(dpiflow({"run", "/nonexistent/wf.yaml"}).code, 2);
}

// The campaigns shipped in workflows/ (README, docs) stay valid as the stages' schemas change: each one
// passes `dpiflow validate` (exit 0, nothing run). A parameter renamed in a stage without its workflow fails
// here.
TEST(CliInput, ShippedWorkflowsValidate) {
  namespace fs = std::filesystem;
  std::size_t n = 0;
  for (const char* dir : {"/workflows", "/workflows/examples"})
    for (const auto& e : fs::directory_iterator(std::string(DPIFLOW_SOURCE_DIR) + dir)) {
      if (e.path().extension() != ".yaml") continue;
      auto r =
          dpiflow({"validate", e.path().string()}, DPIFLOW_SOURCE_DIR);  // run from the root, as in README
      EXPECT_EQ(r.code, 0) << e.path() << ":\n" << r.err;
      ++n;
    }
  EXPECT_GE(n, 6u) << "quickstart, paper, paper-physical, validation, the impact grids and the examples";
}

}  // namespace
}  // namespace dpiflow::testing
