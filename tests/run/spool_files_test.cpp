// Result files: atomic writes (a writer killed mid-write leaves no half result), validation on read.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <thread>

#include "engine/run/documents.hpp"
#include "run_test_util.hpp"

namespace dpiflow::testing {
namespace {
namespace fs = std::filesystem;

TEST(SpoolFiles, KilledMidWriteLeavesNoHalfResult) {
  ScratchDir d;
  // A result big enough (~1.5 MB) that the write takes a while, so kills land inside it.
  run::ResultFile r;
  r.key = "bigkey";
  r.attempt = 1;
  r.ok = true;
  Rows rows;
  rows.columns = {"a", "b", "c"};
  for (int i = 0; i < 60000; ++i) rows.data.push_back(Json::array({i, i * 0.5, "row"}));
  r.output.result = Json{{"n", 60000}};
  r.output.tables["t"] = rows;
  const std::string text = run::result_to_json(r).dump();
  ASSERT_GT(text.size(), 1u << 20);
  const std::string path = d.path + "/bigkey.1.result.json";

  std::mt19937 rng(42);
  int partial_seen = 0, complete_seen = 0;
  for (int trial = 0; trial < 20; ++trial) {
    fs::remove(path);
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      run::write_file_atomic(path, text);
      ::_exit(0);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<int>(0, 15000)(rng)));
    ::kill(pid, SIGKILL);
    int st = 0;
    ::waitpid(pid, &st, 0);
    if (fs::exists(path)) {
      // Present means complete: the full document, valid, ours.
      auto back = run::read_result_file(path, "bigkey", 1);
      ASSERT_TRUE(back) << "trial " << trial << ": a result file exists but is not valid";
      EXPECT_EQ(back->output.tables["t"].data.size(), 60000u);
      ++complete_seen;
    } else {
      ++partial_seen;
      EXPECT_FALSE(run::read_result_file(path, "bigkey", 1));
    }
  }
  // Both outcomes happened, so the kills really landed mid-write.
  EXPECT_GT(partial_seen, 0);
  EXPECT_GT(complete_seen + partial_seen, 19);
}

TEST(SpoolFiles, TruncatedOrForeignResultIsRejected) {
  ScratchDir d;
  run::ResultFile r;
  r.key = "k1";
  r.attempt = 3;
  r.ok = true;
  r.output.result = Json{{"x", 1.0}};
  const std::string text = run::result_to_json(r).dump();
  const std::string path = d.file("k1.3.result.json", text);
  std::string why;
  EXPECT_TRUE(run::read_result_file(path, "k1", 3, &why)) << why;
  EXPECT_FALSE(run::read_result_file(path, "k1", 4, &why));
  EXPECT_NE(why.find("belongs to"), std::string::npos);
  d.file("k1.3.result.json", text.substr(0, text.size() / 2));
  EXPECT_FALSE(run::read_result_file(path, "k1", 3, &why));
  EXPECT_NE(why.find("unreadable"), std::string::npos) << why;
  // NaN turns into null in JSON: a non-number result document is refused.
  d.file("k1.3.result.json",
         R"({"key":"k1","attempt":3,"status":"ok","output":{"result":[1,2],"tables":{},"warnings":[]}})");
  EXPECT_FALSE(run::read_result_file(path, "k1", 3, &why));
}

TEST(SpoolFiles, InputDocumentRoundTrips) {
  StageInput in;
  in.stage = "noop";
  in.key = "abc";
  in.params = Json{{"x", 2.0}};
  in.work_dir = "/w";
  in.artefact_dir = "/a";
  UpstreamInput u;
  u.name = "up";
  u.stage = "noop";
  u.key = "k0";
  u.params = Json{{"x", 1.0}};
  u.labels = Json{{"x", 1.0}};
  u.result = Json{{"sum", 1.0}};
  u.tables["t"] = Rows{{"a", "b"}, Json::array({Json::array({1, 2.5})})};
  in.upstream.push_back(u);
  Json doc = run::input_to_json(in, "down", Json{{"x", 2.0}});
  EXPECT_EQ(doc["name"], "down");
  StageInput back = run::input_from_json(Json::parse(doc.dump()));
  EXPECT_EQ(back.key, "abc");
  EXPECT_EQ(back.params, in.params);
  ASSERT_EQ(back.upstream.size(), 1u);
  EXPECT_EQ(back.upstream[0].result, u.result);
  EXPECT_EQ(back.upstream[0].tables["t"].columns, u.tables["t"].columns);
  EXPECT_EQ(back.upstream[0].tables["t"].data, u.tables["t"].data);
  EXPECT_EQ(back.work_dir, "/w");
}

TEST(SpoolFiles, MovingFormsWriteTheSameDocumentsAndTakeTheRows) {
  // The rvalue forms move the typed rows (a stage II result holds millions) instead of copying them: the
  // documents must be the same as the copying forms', and the rows must have left their source.
  StageInput in;
  in.stage = "noop";
  in.key = "abc";
  in.params = Json{{"x", 2.0}};
  UpstreamInput u;
  u.name = "up";
  u.stage = "noop";
  u.key = "k0";
  u.result = Json{{"sum", 1.0}};
  u.tables["t"] = Rows{{"a", "b"}, Json::array({Json::array({1, 2.5}), Json::array({3, -4.0})})};
  in.upstream.push_back(u);
  const Json copied = run::input_to_json(in, "down", Json{{"x", 2.0}});
  const Json moved = run::input_to_json(std::move(in), "down", Json{{"x", 2.0}});
  EXPECT_EQ(moved, copied);
  EXPECT_TRUE(in.upstream.empty());  // NOLINT(bugprone-use-after-move): checking that it was moved
  StageInput back = run::input_from_json(Json(copied));
  EXPECT_EQ(back.upstream.at(0).tables.at("t").data, u.tables.at("t").data);
  EXPECT_EQ(run::input_from_json(copied).upstream.at(0).tables.at("t").data, u.tables.at("t").data);

  run::ResultFile r;
  r.key = "abc";
  r.attempt = 3;
  r.ok = true;
  r.output.result = Json{{"n", 2}};
  r.output.tables["t"] = u.tables.at("t");
  r.output.warnings = {"w"};
  const Json rc = run::result_to_json(r);
  const Json rm = run::result_to_json(std::move(r));
  EXPECT_EQ(rm, rc);
  EXPECT_TRUE(r.output.tables.empty());  // NOLINT(bugprone-use-after-move)
  const StageOutput o = run::output_from_json(Json(rc.at("output")));
  EXPECT_EQ(o.tables.at("t").data, u.tables.at("t").data);
  EXPECT_EQ(o.warnings, std::vector<std::string>{"w"});
  EXPECT_EQ(run::output_from_json(rc.at("output")).result, Json({{"n", 2}}));
}

TEST(SpoolFiles, StderrTailStartsAtALineBoundary) {
  ScratchDir d;
  std::string text;
  for (int i = 0; i < 1000; ++i) text += "line " + std::to_string(i) + "\n";
  auto p = d.file("x.stderr", text);
  auto tail = run::file_tail(p, 100);
  EXPECT_LE(tail.size(), 100u);
  EXPECT_EQ(tail.rfind("line", 0), 0u) << tail;
  EXPECT_NE(tail.find("line 999"), std::string::npos);
  EXPECT_EQ(run::file_tail(d.path + "/missing"), "");
}

}  // namespace
}  // namespace dpiflow::testing
