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
