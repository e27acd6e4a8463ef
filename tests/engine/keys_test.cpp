// Task identity: keys come from canonical content (values, SI units, sorted keys), never from order or
// indices.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "fake_stages.hpp"

using namespace dpiflow;

namespace {

const char* kBase = R"(campaign: keys
tasks:
  impact:
    stage: impact
    params:
      carrier: {diameter: 100 um, density: 1500}
      drug_count: 200
    sweep:
      velocity: [5 m/s, 10 m/s]
      angle: [45 deg, 90 deg]
  surface:
    stage: surface
    needs: impact
    group_by: carrier.diameter
  report:
    stage: dispersion
    needs: impact
  inhaler:
    stage: inhaler
    params: {carrier.diameter: 100 um}
)";

// name -> set of keys
std::map<std::string, std::set<std::string>> keys_by_name(const Workflow& w) {
  std::map<std::string, std::set<std::string>> out;
  for (const auto& t : w.tasks) out[t.name].insert(t.key);
  return out;
}

// label text of the velocity/angle point -> key, for one task name
std::map<std::string, std::string> keys_by_point(const Workflow& w, const std::string& name) {
  std::map<std::string, std::string> out;
  for (const auto& t : w.tasks)
    if (t.name == name) out[t.labels.dump()] = t.key;
  return out;
}

}  // namespace

TEST(TaskKey, CanonicalTextIsWhatIsHashed) {
  // docs/canonical-form.md: sha256 of {"params":...,"stage":...,"upstream":[...],"version":...}
  const Json params = {{"b", {{"y", 2}, {"x", 1.5}}}, {"a", "s"}};
  EXPECT_EQ(
      task_key("st", "1", params, {"k1", "k2"}),
      sha256_hex(
          R"({"params":{"a":"s","b":{"x":1.5,"y":2}},"stage":"st","upstream":["k1","k2"],"version":"1"})"));
  // 15 significant digits, %.15g
  EXPECT_EQ(task_key("st", "1", Json{{"v", 0.1 + 0.2}}, {}),
            sha256_hex(R"({"params":{"v":0.3},"stage":"st","upstream":[],"version":"1"})"));
  EXPECT_EQ(task_key("st", "1", Json{{"v", 1e-4}}, {}),
            sha256_hex(R"({"params":{"v":0.0001},"stage":"st","upstream":[],"version":"1"})"));
}

TEST(TaskKey, EveryPartMatters) {
  const Json p = {{"v", 1.0}};
  const std::string k = task_key("s", "1", p, {"a", "b"});
  EXPECT_EQ(k.size(), 64u);
  EXPECT_NE(k, task_key("t", "1", p, {"a", "b"}));
  EXPECT_NE(k, task_key("s", "2", p, {"a", "b"}));
  EXPECT_NE(k, task_key("s", "1", Json{{"v", 1.5}}, {"a", "b"}));
  EXPECT_NE(k, task_key("s", "1", p, {"b", "a"}));  // upstream order is part of the identity
  EXPECT_NE(k, task_key("s", "1", p, {"a"}));
  EXPECT_EQ(k, task_key("s", "1", p, {"a", "b"}));
}

TEST(TaskKey, ReorderedKeysAndOtherUnitsGiveTheSameKeys) {
  const char* other = R"(tasks:
  inhaler:
    params: {carrier: {diameter: 0.1 mm}}
    stage: inhaler
  report:
    needs: impact
    stage: dispersion
  surface:
    group_by: carrier.diameter
    needs: impact
    stage: surface
  impact:
    sweep:
      angle: [1.5707963267949, 0.785398163397448]
      velocity: [36 km/h, 5]
    stage: impact
    params:
      drug_count: 200
      carrier.density: 1.5 g/cm^3
      carrier.diameter: 1e-4
campaign: keys
)";
  const auto a = fake::parse(kBase);
  const auto b = fake::parse(other);
  ASSERT_EQ(a.tasks.size(), b.tasks.size());
  EXPECT_EQ(keys_by_name(a), keys_by_name(b));
  EXPECT_EQ(keys_by_point(a, "impact"), keys_by_point(b, "impact"));
}

TEST(TaskKey, ExplicitDefaultEqualsOmittedDefault) {
  std::string with = kBase;
  with.replace(with.find("drug_count: 200"), 15,
               "drug_count: 200\n      contact: hertz\n      angle: 90 deg");
  with.replace(with.find("      angle: [45 deg, 90 deg]\n"), 30, "");
  std::string without = kBase;
  without.replace(without.find("      angle: [45 deg, 90 deg]\n"), 30, "");
  EXPECT_EQ(keys_by_name(fake::parse(with)), keys_by_name(fake::parse(without)));
}

TEST(TaskKey, TheCampaignNameIsNotPartOfTheKey) {
  std::string renamed = kBase;
  renamed.replace(0, std::string("campaign: keys").size(), "campaign: another-study");
  EXPECT_EQ(keys_by_name(fake::parse(kBase)), keys_by_name(fake::parse(renamed)));
}

TEST(TaskKey, ChangingOneValueChangesOnlyThatTaskAndItsDependents) {
  std::string changed = kBase;
  changed.replace(changed.find("10 m/s"), 6, "12 m/s");
  const auto a = fake::parse(kBase);
  const auto b = fake::parse(changed);
  // impact tasks at 5 m/s keep their keys, those at 10 m/s change
  std::map<std::string, const TaskSpec*> ka, kb;
  for (const auto& t : a.tasks) ka[t.key] = &t;
  for (const auto& t : b.tasks) kb[t.key] = &t;
  int kept = 0, changed_n = 0;
  for (const auto& t : a.tasks) {
    if (t.name == "impact") {
      const bool slow = t.labels["velocity"].get<double>() == 5;
      EXPECT_EQ(kb.count(t.key) == 1, slow) << t.labels.dump();
      (slow ? kept : changed_n)++;
    }
    if (t.name == "report") {  // point to point: follows its impact
      const bool slow = t.labels["velocity"].get<double>() == 5;
      EXPECT_EQ(kb.count(t.key) == 1, slow) << t.labels.dump();
    }
    if (t.name == "surface") {
      EXPECT_EQ(kb.count(t.key), 0u);  // it gathers every impact
    }
    if (t.name == "coating" || t.name == "inhaler") {
      EXPECT_EQ(kb.count(t.key), 1u) << t.name;
    }
  }
  EXPECT_EQ(kept, 2);
  EXPECT_EQ(changed_n, 2);
}

TEST(TaskKey, AVersionBumpChangesThatStageAndItsDependentsOnly) {
  const auto a = fake::parse(kBase);
  fake::Versions v;
  v.impact = "2";
  const auto b = fake::parse(kBase, v);
  const auto ka = keys_by_name(a), kb = keys_by_name(b);
  EXPECT_EQ(ka.at("coating"), kb.at("coating"));
  EXPECT_EQ(ka.at("inhaler"), kb.at("inhaler"));
  for (const char* n : {"impact", "surface", "report"})
    for (const auto& k : ka.at(n)) EXPECT_EQ(kb.at(n).count(k), 0u) << n;
  for (const auto& t : b.tasks)
    if (t.stage == "impact") {
      EXPECT_EQ(t.version, "2");
    }
  // a prerequisite's bump reruns the impacts (its dependents) too, but not the inhaler
  fake::Versions c;
  c.coating = "7";
  const auto kc = keys_by_name(fake::parse(kBase, c));
  EXPECT_EQ(ka.at("inhaler"), kc.at("inhaler"));
  for (const char* n : {"coating", "impact", "surface", "report"})
    for (const auto& k : ka.at(n)) EXPECT_EQ(kc.at(n).count(k), 0u) << n;
}

TEST(TaskKey, AddingAGridLevelKeepsTheOtherKeys) {
  std::string extended = kBase;
  extended.replace(extended.find("[5 m/s, 10 m/s]"), 15, "[2 m/s, 5 m/s, 10 m/s, 15 m/s]");
  const auto a = fake::parse(kBase);
  const auto b = fake::parse(extended);
  const auto ka = keys_by_name(a), kb = keys_by_name(b);
  EXPECT_EQ(ka.at("impact").size(), 4u);
  EXPECT_EQ(kb.at("impact").size(), 8u);
  for (const char* n : {"impact", "report", "coating", "inhaler"})
    for (const auto& k : ka.at(n)) EXPECT_EQ(kb.at(n).count(k), 1u) << n;
  // and an inserted level in the middle does not shift anything either (values, not indices)
  std::string reordered = kBase;
  reordered.replace(reordered.find("[5 m/s, 10 m/s]"), 15, "[10 m/s, 7 m/s, 5 m/s]");
  const auto kr = keys_by_name(fake::parse(reordered));
  for (const auto& k : ka.at("impact")) {
    EXPECT_EQ(kr.at("impact").count(k), 1u);
  }
}

TEST(TaskKey, FanInKeyDoesNotDependOnTheOrderOfItsInputs) {
  std::string reordered = kBase;
  reordered.replace(reordered.find("[5 m/s, 10 m/s]"), 15, "[10 m/s, 5 m/s]");
  reordered.replace(reordered.find("[45 deg, 90 deg]"), 16, "[90 deg, 45 deg]");
  EXPECT_EQ(keys_by_name(fake::parse(kBase)), keys_by_name(fake::parse(reordered)));
}
