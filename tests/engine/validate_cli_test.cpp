// `dpiflow validate` end to end, through the real binary and the real `noop` stage.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "engine/core/json.hpp"

namespace {

struct Result {
  int code = -1;
  std::string out;
};

// Runs the dpiflow binary with `args`; stdout and stderr together.
Result run(const std::string& args) {
  Result r;
  const std::string cmd = std::string(DPIFLOW_BIN) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string write(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / ("dpiflow-validate-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST(ValidateCli, GoodWorkflowSummary) {
  const auto f = write("good.yaml", R"(campaign: cli-good
tasks:
  a:
    stage: noop
    sweep: {x: [1, 2, 3], sleep: [0, 1 ms]}
  b:
    stage: noop
    needs: a
)");
  auto r = run("validate " + f);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("campaign  cli-good"), std::string::npos) << r.out;
  const auto total = r.out.find("total ");
  ASSERT_NE(total, std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(" 12 tasks", total), r.out.find_first_not_of(' ', total + 5) - 1) << r.out;
  r = run("validate --print-tasks " + f);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("sleep=0.001_s x=2"), std::string::npos) << r.out;
  r = run("validate --json --print-tasks " + f);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = dpiflow::Json::parse(r.out);
  EXPECT_EQ(j["ok"], true);
  EXPECT_EQ(j["total"], 12);
  EXPECT_EQ(j["tasks_per_name"]["a"], 6);
  EXPECT_EQ(j["tasks"].size(), 12u);
  EXPECT_EQ(j["tasks"][0]["key"].get<std::string>().size(), 64u);
}

TEST(ValidateCli, BadWorkflowListsEveryProblemAndExits2) {
  const auto f = write("bad.yaml", R"(campaign: cli-bad
tasks:
  a:
    stage: noop
    params: {sleep: -1 s, colour: red}
    sweep: {x: [1, 2 m]}
  b: {stage: nope, needs: c}
)");
  auto r = run("validate " + f);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(f + ":5:21: error: tasks.a.params.sleep: sleep -1 s is below the minimum 0 s"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(f + ":5:27: error: tasks.a.params.colour: unknown parameter 'colour'"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("tasks.a.sweep.x[1]: unit 'm' is a length, expected dimensionless"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("tasks.b.stage: unknown stage 'nope'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tasks.b.needs: needs 'c', which is not a task of this workflow"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("5 problems, nothing was run"), std::string::npos) << r.out;
  r = run("validate --json " + f);
  EXPECT_EQ(r.code, 2);
  const auto j = dpiflow::Json::parse(r.out);
  EXPECT_EQ(j["ok"], false);
  EXPECT_EQ(j["problems"].size(), 5u);
  std::set<int> lines;
  for (const auto& pr : j["problems"]) lines.insert(pr["line"].get<int>());
  EXPECT_EQ(lines, (std::set<int>{5, 6, 7}));
  r = run("validate /nonexistent/wf.yaml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("/nonexistent/wf.yaml: error: cannot read the workflow file"), std::string::npos)
      << r.out;
}
