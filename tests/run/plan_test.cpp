// `plan`'s reasons and estimates, on hand-built workflows and an in-memory source.
#include <gtest/gtest.h>

#include "engine/run/plan.hpp"
#include "run_test_util.hpp"

namespace dpiflow::testing {
namespace {

struct FakeSource : run::PlanSource {
  std::vector<store::StoredResult> stored;
  std::optional<double> median;
  int tasks_of_stage_calls = 0;
  std::unordered_set<std::string> done_keys(const std::vector<std::string>& keys) override {
    std::unordered_set<std::string> out;
    for (const auto& k : keys)
      for (const auto& s : stored)
        if (s.key == k && !without_result.count(k)) out.insert(k);
    return out;
  }
  std::vector<store::StoredResult> tasks_of_stage(const std::string& stage) override {
    ++tasks_of_stage_calls;
    std::vector<store::StoredResult> out;
    for (const auto& s : stored)
      if (s.stage == stage) out.push_back(s);
    return out;
  }
  std::optional<double> median_wall_s(const std::string&) override { return median; }
  std::unordered_map<std::string, std::string> partial;
  std::unordered_set<std::string> without_result;  // registered tasks whose attempts failed
  std::unordered_map<std::string, std::string> partial_results(const std::vector<std::string>&) override {
    return partial;
  }
  void add(const TaskSpec& t) {
    store::StoredResult r;
    r.key = t.key;
    r.stage = t.stage;
    r.version = t.version;
    r.params = t.params;
    stored.push_back(r);
  }
};

TEST(Plan, APartialResultIsToRunAndSaysWhy) {
  WfBuilder b;
  auto a1 = b.add("a", "noop", noop(1));
  auto a2 = b.add("a", "noop", noop(2));
  auto g = b.add("g", "noop", noop(0), {a1, a2}, {}, 1);
  FakeSource src;
  for (const auto& t : b.wf.tasks) src.add(t);
  src.partial[g] = R"({"of":2,"used":["x@1"]})";
  auto plan = run::make_plan(b.wf, src, {});
  EXPECT_EQ(plan.cached, 2u);
  EXPECT_EQ(plan.to_run, 1u);
  const auto text = plan.format(false);
  EXPECT_NE(text.find("1 to run: partial result (computed from 1 of 2 inputs, the others failed or have no "
                      "result): recomputed if its inputs differ now, else reused"),
            std::string::npos)
      << text;
  src.without_result.insert(a2);
  const auto again = run::make_plan(b.wf, src, {}).format(false);
  EXPECT_NE(again.find("1 to run: no result yet (its earlier attempts failed or were cut short)"),
            std::string::npos)
      << again;
}

TEST(Plan, DiffPathsOfNestedDocuments) {
  Json a{{"carrier", {{"diameter", 1e-4}, {"density", 1500}}}, {"angles", {1, 2, 3}}, {"v", 5}};
  Json b{{"carrier", {{"diameter", 1.3e-4}, {"density", 1500}}}, {"angles", {1, 2, 4}}, {"w", 5}};
  EXPECT_EQ(run::differing_paths(a, b),
            (std::vector<std::string>{"angles[2]", "carrier.diameter", "v", "w"}));
  EXPECT_TRUE(run::differing_paths(a, a).empty());
}

TEST(Plan, ReasonsPerTaskAndEstimate) {
  WfBuilder b;
  auto a1 = b.add("a", "noop", noop(1));
  auto a2 = b.add("a", "noop", noop(2));
  auto a3 = b.add("a", "noop", noop(3, {{"sleep", 0.5}}));
  auto c = b.add("c", "noop", noop(9), {a1});
  auto m = b.add("m", "command", Json{{"command", {"true"}}});
  FakeSource src;
  src.add(b.wf.tasks[b.wf.index[a1]]);
  // c's twin is stored with the same params but it depends on a changed upstream: give it another key.
  TaskSpec c_old = b.wf.tasks[b.wf.index[c]];
  c_old.key = "old-c";
  src.add(c_old);
  src.median = 2.0;
  run::PlanOptions opt;
  opt.jobs = 2;
  opt.verbose = true;
  // a1 cached; a2 differs in x from a1; a3 in x and sleep; c cached; m: no command task stored.
  auto plan = run::make_plan(b.wf, src, opt);
  ASSERT_EQ(plan.names.size(), 3u);
  EXPECT_EQ(plan.names[0].name, "a");
  EXPECT_EQ(plan.names[0].cached, 1u);
  EXPECT_EQ(plan.names[0].to_run, 2u);
  EXPECT_EQ(plan.names[0].reasons.at("parameters differ in x"), 1u);
  EXPECT_EQ(plan.names[0].reasons.at("parameters differ in sleep, x"), 1u);
  EXPECT_EQ(plan.names[1].to_run, 1u);  // c: not cached under its key
  EXPECT_EQ(plan.names[1].reasons.begin()->first, "upstream differs");
  EXPECT_EQ(plan.names[2].reasons.at("no cached task of this stage"), 1u);
  EXPECT_DOUBLE_EQ(plan.names[0].estimate_s, 2.0 * 2 / 2);
  EXPECT_EQ(plan.to_run, 4u);
  const auto text = plan.format(true);
  EXPECT_NE(text.find("x (1.0 -> 2.0)"), std::string::npos) << text;
  EXPECT_EQ(src.tasks_of_stage_calls, 2) << "stored tasks are read once per stage";
  (void)a2;
  (void)a3;
  (void)m;
}

TEST(Plan, RerunForcesTheStageAndDownstream) {
  WfBuilder b;
  auto a = b.add("a", "noop", noop(1));
  auto c = b.add("c", "noop", noop(2), {a});
  auto o = b.add("o", "noop", noop(3));
  FakeSource src;
  for (const auto& t : b.wf.tasks) src.add(t);
  run::PlanOptions opt;
  opt.rerun = {"a"};
  auto plan = run::make_plan(b.wf, src, opt);
  EXPECT_EQ(plan.to_run, 2u);
  EXPECT_EQ(plan.names[0].reasons.at("forced by --rerun"), 1u);
  EXPECT_EQ(plan.names[1].reasons.at("an upstream task is rerun (--rerun)"), 1u);
  EXPECT_EQ(plan.names[2].cached, 1u);
  (void)c;
  (void)o;
}

TEST(Plan, VersionChangeIsNamed) {
  WfBuilder b;
  auto a = b.add("a", "noop", noop(1));
  FakeSource src;
  TaskSpec old = b.wf.tasks[0];
  old.key = "older";
  old.version = "0";
  src.add(old);
  auto plan = run::make_plan(b.wf, src, run::PlanOptions{});
  EXPECT_EQ(plan.names[0].reasons.begin()->first, "stage version differs");
  EXPECT_EQ(plan.names[0].estimate_s, 0.0);
  EXPECT_FALSE(plan.estimate_complete);
  (void)a;
}

}  // namespace
}  // namespace dpiflow::testing
