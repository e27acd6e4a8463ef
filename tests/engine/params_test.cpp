// canonical_params(): the entry point other commands use (e.g. `dpiflow dem SCENE.yaml`).
#include <gtest/gtest.h>

#include "engine/workflow/canonical_json.hpp"
#include "fake_stages.hpp"

using namespace dpiflow;

namespace {
Json canon(const std::string& yaml, std::vector<Diagnostic>& problems, const Json& named = Json::object()) {
  auto r = fake::registry();
  return canonical_params(*r.find("impact"), YAML::Load(yaml), "scene.yaml", "params", named, problems);
}
}  // namespace

TEST(CanonicalParams, DefaultsUnitsAndNesting) {
  std::vector<Diagnostic> p;
  const Json a = canon("{carrier.diameter: 100 um, velocity: 36 km/h, series_times: [1 us, 2 us]}", p);
  ASSERT_TRUE(p.empty()) << p[0].format();
  EXPECT_EQ(a["carrier"]["diameter"], 1e-4);
  EXPECT_EQ(a["carrier"]["density"], 1500.0);
  EXPECT_EQ(a["carrier"]["youngs_modulus"], 3e9);
  EXPECT_EQ(a["drug"]["diameter"], 2e-6);
  EXPECT_EQ(a["velocity"], 10.0);
  EXPECT_TRUE(a["velocity"].is_number_float());
  EXPECT_EQ(a["orientation"], 0);
  EXPECT_TRUE(a["orientation"].is_number_integer());
  EXPECT_EQ(a["contact"], "hertz");
  EXPECT_EQ(a["adhesion"], true);
  EXPECT_EQ(a["series_times"], (Json{1e-6, 2e-6}));
  const Json b = canon("{velocity: 10, carrier: {diameter: 0.1 mm}, series_times: [1e-6, 2e-6]}", p);
  EXPECT_EQ(wf::canonical_json(a), wf::canonical_json(b));
}

TEST(CanonicalParams, NamedSetsFromJson) {
  std::vector<Diagnostic> p;
  const Json named = {{"materials", {{"stiff", {{"youngs_modulus", "9 GPa"}}}}},
                      {"sets", {{"base", {{"velocity", "5 m/s"}}}}}};
  const Json a = canon("{use: base, carrier: {material: stiff, diameter: 100 um}}", p, named);
  ASSERT_TRUE(p.empty()) << p[0].format();
  EXPECT_EQ(a["velocity"], 5.0);
  EXPECT_EQ(a["carrier"]["youngs_modulus"], 9e9);
  EXPECT_FALSE(a.contains("use"));
}

TEST(CanonicalParams, ProblemsCarryThePrefixAndLocation) {
  std::vector<Diagnostic> p;
  canon("velocity: 5\ncarrier:\n  diameter: 5 kg\n  colour: red\n", p);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].format(),
            "scene.yaml:3:13: error: params.carrier.diameter: unit 'kg' is a mass, expected a length (m)");
  EXPECT_EQ(p[1].path, "params.carrier.colour");
  EXPECT_EQ(p[1].line, 4);
  EXPECT_EQ(p[1].column, 3);
}

// A built-in material brings only the properties the stage declares where it is used: the fake impact stage's
// `drug` group has a diameter but no density or modulus, so `drug: {material: lactose}` takes nothing from it
// (as the real impact stage's `wall: {material: wall}` must not bring the preset's density).
TEST(CanonicalParams, BuiltInPresetAppliesOnlyDeclaredKeys) {
  std::vector<Diagnostic> p;
  const Json a = canon("{velocity: 5, carrier: {diameter: 100 um}, drug: {material: lactose}}", p);
  ASSERT_TRUE(p.empty()) << p[0].format();
  EXPECT_EQ(a["drug"], (Json{{"diameter", 2e-6}}));
  // where the keys are declared, the same preset still applies them
  const Json b = canon("{velocity: 5, carrier: {diameter: 100 um, material: lactose}}", p);
  ASSERT_TRUE(p.empty()) << p[0].format();
  EXPECT_EQ(b["carrier"]["density"], 1590.0);
  EXPECT_EQ(b["carrier"]["youngs_modulus"], 4e9);
  // at the top level (no density there either) it brings nothing and is no error
  const Json c = canon("{material: mannitol, velocity: 5, carrier: {diameter: 100 um}}", p);
  ASSERT_TRUE(p.empty()) << p[0].format();
  EXPECT_FALSE(c.contains("density"));
  EXPECT_FALSE(c.contains("material"));
}

TEST(CanonicalParams, UndeclaredKeysWrittenByTheUserStayErrors) {
  std::vector<Diagnostic> p;
  // explicitly next to the preset
  canon("{velocity: 5, carrier: {diameter: 100 um}, drug: {material: lactose, density: 1500}}", p);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].path, "params.drug.density");
  EXPECT_NE(p[0].message.find("unknown parameter 'drug.density'"), std::string::npos) << p[0].message;
  // in a material of the workflow's own `materials:` block (written by the user, so not filtered)
  p.clear();
  const Json named = {{"materials", {{"dense", {{"density", 1700}}}}}};
  canon("{velocity: 5, carrier: {diameter: 100 um}, drug: {material: dense}}", p, named);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].message.find("unknown parameter 'drug.density'"), std::string::npos) << p[0].message;
  // a workflow material that starts from a built-in one: the built-in part is filtered, the rest is not
  p.clear();
  const Json chained = {{"materials", {{"coarse", {{"material", "lactose"}, {"diameter", "5 um"}}}}}};
  const Json d = canon("{velocity: 5, carrier: {diameter: 100 um}, drug: {material: coarse}}", p, chained);
  ASSERT_TRUE(p.empty()) << p[0].format();
  EXPECT_EQ(d["drug"], (Json{{"diameter", 5e-6}}));
}
