// Limits of input (docs/workflow.md, "Limits of input"): alias bombs, recursive aliases, nesting, binary
// files, and fan-in min_inputs checked per group.
#include <gtest/gtest.h>

#include <chrono>

#include "engine/workflow/yaml_load.hpp"
#include "fake_stages.hpp"

using namespace dpiflow;

namespace {

// Nine levels of nine aliases each: 9^9 (~3.9e8) scalars, ~4.3e8 nodes once expanded; `levels` levels.
std::string alias_bomb(int levels) {
  std::string s = "campaign: x\nl0: &l0 [x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < levels; ++i) {
    const std::string prev = "*l" + std::to_string(i - 1);
    s += "l" + std::to_string(i) + ": &l" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) s += (k ? ", " : "") + prev;
    s += "]\n";
  }
  return s + "tasks: {a: {stage: impact}}\n";
}

Diagnostic only_problem(const std::string& yaml) {
  const auto p = fake::problems(yaml);
  EXPECT_EQ(p.size(), 1u);
  return p.empty() ? Diagnostic{} : p[0];
}

}  // namespace

TEST(InputLimits, AliasesAreCountedExpanded) {
  // a: 1 list + 2 scalars, b: 1 list + 2 aliases of 3 nodes each; plus the root map and its 2 keys. In the
  // bomb: l0 = 10 nodes, l1 = 1 + 9*10 = 91, l2 = 1 + 9*91 = 820; plus the root map, its 5 keys, the
  // campaign's value and the 5 nodes of `{a: {stage: impact}}`
  EXPECT_EQ(wf::expanded_yaml_nodes("a: &a [x, x]\nb: [*a, *a]\n", "f.yaml"), 1u + 2 + 3 + 1 + 2 * 3);
  const std::string three = alias_bomb(3);
  EXPECT_EQ(wf::expanded_yaml_nodes(three, "f.yaml"), 1u + 5 + 1 + 10 + 91 + 820 + 5);
}

TEST(InputLimits, AliasBombStopsAtTheLimitAtTheAlias) {
  const auto t0 = std::chrono::steady_clock::now();
  const Diagnostic d = only_problem(alias_bomb(9));  // would expand to ~4.3e8 nodes
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  EXPECT_EQ(d.file, "/tmp/wf/test.yaml");
  // l5 has 597,871 nodes and everything before it ~672,600: l6's first alias of l5 (line 8, column 10)
  // crosses 1,000,000
  EXPECT_EQ(d.line, 8);
  EXPECT_EQ(d.column, 10);
  EXPECT_NE(d.message.find("more than 1000000 nodes once its aliases are expanded"), std::string::npos)
      << d.format();
  // a lower limit stops earlier; the same text under the limit is counted exactly
  EXPECT_THROW(wf::expanded_yaml_nodes(alias_bomb(9), "f.yaml", 1000), InputError);
  EXPECT_NO_THROW(wf::expanded_yaml_nodes(alias_bomb(4), "f.yaml"));
}

TEST(InputLimits, RecursiveAliasIsRefusedNotFollowed) {
  // yaml-cpp builds a cycle for an alias inside the node it names; walking it used to crash (stack overflow)
  Diagnostic d = only_problem("campaign: x\nsets:\n  s: &s {a: 1, b: [*s]}\ntasks: {a: {stage: impact}}\n");
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 20);
  EXPECT_EQ(d.message, "recursive alias '*s': it names a list or mapping that contains it");
  // an anchor used after its node is closed, and one redefined, are fine
  EXPECT_EQ(wf::expanded_yaml_nodes("a: &a [1]\nb: *a\nc: &a [2, 3]\nd: *a\n", "f.yaml"),
            1u + 4 + 2 + 2 + 3 + 3);
}

TEST(InputLimits, DeepNestingIsRefusedWithItsPlace) {
  const std::string yaml = "campaign: x\ntasks: " + std::string(10000, '[') + std::string(10000, ']') + "\n";
  const Diagnostic d = only_problem(yaml);
  EXPECT_EQ(d.line, 2);
  EXPECT_EQ(d.column, 8 + wf::kMaxYamlDepth - 1);  // the first list one level too deep
  EXPECT_NE(d.message.find("nesting too deep: more than 200 lists or mappings"), std::string::npos)
      << d.format();
  // 200 levels are fine (the root mapping is one)
  const std::string ok = "a: " + std::string(199, '[') + std::string(199, ']') + "\n";
  EXPECT_NO_THROW(wf::load_yaml_text(ok, "f.yaml"));
}

TEST(InputLimits, BinaryFilesAreNotYaml) {
  const char nul[] = "campaign: x\ntasks:\n  a: {st\0age: impact}\n";
  Diagnostic d = only_problem(std::string(nul, sizeof nul - 1));
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 9);
  EXPECT_NE(d.message.find("not a text YAML file: a NUL byte at byte offset 27"), std::string::npos)
      << d.format();
  d = only_problem("campaign: x\xff\xfe\ntasks: {}\n");
  EXPECT_EQ(d.line, 1);
  EXPECT_EQ(d.column, 12);
  EXPECT_NE(d.message.find("a byte that is not UTF-8 text at byte offset 11"), std::string::npos)
      << d.format();
  // UTF-8 text is fine (the message is about the stage, not the bytes)
  d = only_problem("campaign: x\ndescription: \xc2\xb5m und \xe2\x82\xac\ntasks: {a: {stage: nope}}\n");
  EXPECT_NE(d.message.find("unknown stage 'nope'"), std::string::npos) << d.format();
}

TEST(InputLimits, OneDocumentPerFileAndTabsAreNamed) {
  Diagnostic d = only_problem("campaign: x\ntasks: {a: {stage: impact}}\n---\ncampaign: y\n");
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 1);
  EXPECT_NE(d.message.find("a second YAML document starts here"), std::string::npos) << d.format();
  EXPECT_NO_THROW(wf::load_yaml_text("---\na: 1\n...\n", "f.yaml"));  // markers around one document
  d = only_problem("campaign: x\ntasks:\n\ta: {stage: impact}\n");
  EXPECT_EQ(d.line, 3);
  EXPECT_NE(d.message.find("(this line is indented with a tab: YAML indents with spaces)"), std::string::npos)
      << d.format();
}

TEST(InputLimits, MinInputsIsCheckedPerGroup) {
  const char* yaml = R"(campaign: x
tasks:
  a:
    stage: impact
    params: {carrier.diameter: 50 um}
    sweep: {velocity: [1, 2, 3, 4]}
  b:
    stage: impact
    params: {carrier.diameter: 80 um}
    sweep: {velocity: [1, 2, 3]}
  s:
    stage: surface
    needs: [a, b]
    group_by: carrier.diameter
    min_inputs: 4
)";
  // the 50 um group has 4 tasks, the 80 um group 3: min_inputs 4 fails for the 80 um group
  const Diagnostic d = only_problem(yaml);
  EXPECT_EQ(d.path, "tasks.s.min_inputs");
  EXPECT_EQ(d.line, 15);
  EXPECT_EQ(d.column, 17);
  EXPECT_NE(
      d.message.find("min_inputs is 4, but the group {\"carrier.diameter\":8e-05} gathers only 3 inputs"),
      std::string::npos)
      << d.format();
  // 3 holds for every group
  std::string fine = yaml;
  fine.replace(fine.find("min_inputs: 4"), 13, "min_inputs: 3");
  EXPECT_NO_THROW(fake::parse(fine));
}
