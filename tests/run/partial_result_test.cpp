// Partial results (docs/canonical-form.md): a fan-in that ran with a failed input, and what depends on it,
// are recorded as partial; the next run recomputes them once the missing input exists and reuses them (no new
// attempt) while it still fails.
#include <gtest/gtest.h>

#include "engine/run/inline_executor.hpp"
#include "engine/run/local_executor.hpp"
#include "engine/run/partial_inputs.hpp"
#include "engine/run/scheduler.hpp"
#include "scheduler_harness.hpp"

namespace dpiflow::testing {
namespace {
using store::AttemptStatus;

// Three inputs (sums 1, 2, 4), the first a program that fails while `marker` is absent; a fan-in g
// (min_inputs 2) sums them, d sums g.
struct Campaign {
  WfBuilder b;
  std::string a1, a2, a3, g, d;
  Campaign(const ScratchDir& dir, const std::string& marker) {
    auto script = dir.file("a1.sh",
                           "#!/bin/sh\ncat >/dev/null\n[ -e " + marker +
                               " ] || { echo no marker >&2; exit 3; }\necho '{\"sum\": 1}'\n",
                           true);
    a1 = b.add("a", "command", Json{{"command", {script}}});
    a2 = b.add("a", "noop", noop(2));
    a3 = b.add("a", "noop", noop(4));
    g = b.add("g", "noop", noop(0), {a1, a2, a3}, {}, 2);
    d = b.add("d", "noop", noop(0), {g});
  }
};

TEST(PartialResult, AFanInOnFailedInputsIsRecordedAsPartialWithWhatItUsed) {
  Harness h;
  Campaign c(h.dir, h.dir.path + "/marker");
  auto s = h.run(c.b.wf);
  EXPECT_EQ(s.exit_code(), 1) << s.format();
  ASSERT_TRUE(h.store.results.count(c.g)) << s.format();
  EXPECT_DOUBLE_EQ(h.sum(c.g), 6);
  const auto& g = h.store.results.at(c.g);
  ASSERT_FALSE(g.inputs.empty()) << "a fan-in on 2 of 3 inputs must be recorded as partial";
  const Json in = Json::parse(g.inputs);
  EXPECT_EQ(in["of"], 3);
  ASSERT_EQ(in["used"].size(), 2u);
  EXPECT_EQ(in["used"][0], c.a2 + "@" + std::to_string(h.store.results.at(c.a2).attempt));
  EXPECT_EQ(run::describe_partial(g.inputs),
            "computed from 2 of 3 inputs, the others failed or have no result");
  // d had its one input, but that input is partial: so is d.
  ASSERT_TRUE(h.store.results.count(c.d));
  EXPECT_FALSE(h.store.results.at(c.d).inputs.empty());
  EXPECT_EQ(run::describe_partial(h.store.results.at(c.d).inputs),
            "computed from its 1 inputs, one or more of them partial");
  // The inputs themselves are complete.
  EXPECT_TRUE(h.store.results.at(c.a2).inputs.empty());
  auto warned = h.store.last_attempt(c.g)->info.warnings;
  ASSERT_FALSE(warned.empty());
  EXPECT_NE(warned.back().find("partial result: computed from 2 of 3 inputs"), std::string::npos)
      << warned.back();
}

TEST(PartialResult, IsRecomputedOnceTheMissingInputExists) {
  Harness h;
  const std::string marker = h.dir.path + "/marker";
  Campaign c(h.dir, marker);
  h.run(c.b.wf);
  ASSERT_DOUBLE_EQ(h.sum(c.d), 6);
  h.dir.file("marker", "");  // a1 succeeds from now on
  auto s = h.run(c.b.wf);
  EXPECT_EQ(s.exit_code(), 0) << s.format();
  EXPECT_DOUBLE_EQ(h.sum(c.g), 7) << "the fan-in must not keep its fit on 2 of 3 inputs";
  EXPECT_DOUBLE_EQ(h.sum(c.d), 7);
  EXPECT_TRUE(h.store.results.at(c.g).inputs.empty());
  EXPECT_TRUE(h.store.results.at(c.d).inputs.empty());
  EXPECT_EQ(h.store.count(c.g, AttemptStatus::Ok), 2);
  EXPECT_EQ(h.store.count(c.d, AttemptStatus::Ok), 2);
  EXPECT_EQ(h.store.count(c.a2, AttemptStatus::Ok), 1);  // complete results stay cached
  // A third run: everything is complete and cached.
  auto again = h.run(c.b.wf);
  EXPECT_EQ(again.total.cached, 5u) << again.format();
  EXPECT_EQ(again.total.done, 0u);
}

TEST(PartialResult, IsReusedWhileTheMissingInputStillFails) {
  Harness h;
  Campaign c(h.dir, h.dir.path + "/marker");
  h.run(c.b.wf);
  const auto attempts = h.store.attempts.size();
  auto s = h.run(c.b.wf);  // a1 fails again: g and d have the inputs they had
  EXPECT_EQ(s.exit_code(), 1) << s.format();
  EXPECT_EQ(h.store.attempts.size(), attempts + 1) << "only a1 runs again";
  EXPECT_EQ(h.store.count(c.g, AttemptStatus::Ok), 1);
  EXPECT_EQ(h.store.count(c.d, AttemptStatus::Ok), 1);
  EXPECT_EQ(s.total.cached, 4u) << s.format();  // a2, a3 and the reused g and d
  EXPECT_EQ(s.total.failed, 1u);
}

TEST(PartialResult, InputsRecordNamesTheUsedResultsInUpstreamOrder) {
  std::unordered_map<std::string, store::ResultIdentity> ids{{"k1", {7, ""}}, {"k3", {9, ""}}};
  EXPECT_EQ(run::partial_inputs({"k1", "k3"}, ids), "");
  EXPECT_EQ(run::partial_inputs({"k3", "k2", "k1"}, ids), R"({"of":3,"used":["k3@9","k1@7"]})");
  ids["k1"].inputs = R"({"of":2,"used":["x@1"]})";
  EXPECT_EQ(run::partial_inputs({"k1", "k3"}, ids), R"({"of":2,"used":["k1@7","k3@9"]})");
}

}  // namespace
}  // namespace dpiflow::testing
