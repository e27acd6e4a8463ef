// `dpiflow dem SCENE.yaml` and `dpiflow explain` end to end. The scene is the smallest that checks a contact
// law through the whole path (YAML with units -> canonical params -> system -> CSV outputs): an undamped
// Hertz sphere dropped on a plane of the same material, against the closed forms of docs/physics-stage1.md
// section 4.
#include <gtest/gtest.h>

#include <unistd.h>
#include "tests/cli/cli_util.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using dpiflow::testing::CliResult;
using dpiflow::testing::dpiflow_line;
using dpiflow::testing::scratch_dir;
using dpiflow::testing::slurp_file;

// ctest runs every test in its own process (its own pid, its own directory): each test writes its own files
void write(const std::string& name, const std::string& text) {
  fs::create_directories(scratch_dir());
  std::ofstream(scratch_dir() / name) << text;
}

// second line of a CSV, split on commas
std::vector<std::string> row1(const fs::path& p) {
  std::istringstream in(slurp_file(p.string()));
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  std::vector<std::string> f;
  std::istringstream ls(line);
  for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
  return f;
}

const char* kScene = R"(materials:
  glass: {density: 2500, youngs_modulus: 1e8 Pa, poisson: 0.3, damping: 0}
particles:
  - {position: [0, 0, 60 um], diameter: 100 um, material: glass, velocity: [0, 0, -1 m/s]}
walls:
  - {type: plane, point: [0, 0, 0], normal: [0, 0, 1], material: glass}
effects: [hertz]
dt: 20 ns
duration: 60 us
outputs: {final_state: true, contacts: true}
)";

// Checks the drop's contact and rebound in DIR against the closed forms (sphere on a plane of the same
// material, E* = E / (2 (1 - nu^2)), R* = R, m* = m) and returns the Hertz contact time.
double expect_hertz_drop(const fs::path& dir) {
  const double e_star = 1e8 / (2 * (1 - 0.09)), radius = 50e-6, v = 1;
  const double m = 2500 * 4.0 / 3.0 * std::numbers::pi * std::pow(radius, 3);
  const double delta = std::pow(15 * m * v * v / (16 * e_star * std::sqrt(radius)), 0.4);
  const double force = 4.0 / 3.0 * e_star * std::sqrt(radius) * std::pow(delta, 1.5);
  const double tc = 2.868 * std::pow(m * m / (radius * e_star * e_star * v), 0.2);
  const auto c = row1(dir / "dem_contact_row.csv");  // i,j,partner,t_start,t_end,duration,overlap,force
  EXPECT_EQ(c.size(), 8u) << slurp_file((dir / "dem_contact_row.csv").string());
  if (c.size() != 8u) return tc;
  EXPECT_EQ(c[2], "wall");
  EXPECT_NEAR(std::stod(c[5]) / tc, 1.0, 0.01) << "contact duration";
  EXPECT_NEAR(std::stod(c[6]) / delta, 1.0, 0.01) << "peak overlap";
  EXPECT_NEAR(std::stod(c[7]) / force, 1.0, 0.01) << "peak force";
  const auto p = row1(dir / "dem_particle_row.csv");  // id,x,y,z,vx,vy,vz,...
  EXPECT_GE(p.size(), 7u);
  if (p.size() >= 7u) {
    EXPECT_NEAR(std::stod(p[6]), 1.0, 0.005) << "rebound speed of an elastic impact";
  }
  return tc;
}

TEST(DemCli, HertzDropMatchesTheClosedForms) {
  fs::remove_all(scratch_dir());
  write("scene.yaml", kScene);
  const CliResult r = dpiflow_line("dem scene.yaml --out res");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  expect_hertz_drop(scratch_dir() / "res");
}

// The same drop with the adaptive step (no dt given): the step is re-derived after every step, 300 per
// Hertz contact at the speed of approach, and reported as the mean with its range.
TEST(DemCli, AdaptiveStepDropMatchesTheClosedForms) {
  fs::remove_all(scratch_dir());
  std::string scene = kScene;
  scene.replace(scene.find("dt: 20 ns"), 9, "dt_rule: adaptive\nsteps_per_contact: 300");
  write("scene.yaml", scene);
  const CliResult r = dpiflow_line("dem scene.yaml --out res");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const double tc = expect_hertz_drop(scratch_dir() / "res");
  const std::string res = slurp_file((scratch_dir() / "res" / "result.json").string());
  const auto num = [&](const std::string& key) {
    const auto at = res.find("\"" + key + "\":");
    EXPECT_NE(at, std::string::npos) << key << " in " << res;
    return at == std::string::npos ? 0.0 : std::stod(res.substr(at + key.size() + 3));
  };
  // at least 300 steps per contact (the criterion takes the shortest contact time of the scene's pairs,
  // here sphere-sphere, 2^(-1/5) of the sphere-wall one), far larger steps apart
  EXPECT_LE(num("dt_min_s"), tc / 300);
  EXPECT_GT(num("dt_min_s"), 0.5 * tc / 300);
  EXPECT_GT(num("dt_max_s"), 5 * tc / 300);
  EXPECT_NEAR(num("dt_s"), num("time_s") / num("steps"), 1e-9 * num("dt_s"));
}

TEST(DemCli, BadSceneNamesLineKeyAndHint) {
  std::string bad = kScene;
  bad.replace(bad.find("[hertz]"), 7, "[hertz, vdv]");
  write("bad.yaml", bad);
  const CliResult r = dpiflow_line("dem bad.yaml --out res2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.yaml:7:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did you mean 'vdw'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(scratch_dir() / "res2" / "result.json"));
}

// Every scene input error is bad input (exit 2) at its value's line:column with its key path, for `dem` and
// `explain` alike, and nothing runs (no output directory).
TEST(DemCli, SceneInputErrorsNameLineColumnAndKey) {
  struct Bad {
    std::string from, to, where, message;
  };
  const std::vector<Bad> cases = {
      {"diameter: 100 um", "diameter: 0 um", ":4:41: error: particles[0].diameter:", "must be positive"},
      {"normal: [0, 0, 1]", "normal: [0, 0, 0]", ":6:45: error: walls[0].normal:", "non-zero direction"},
      {"velocity: [0, 0, -1 m/s]", "velocity: [0, 0, -1e9 m/s]", ":4:76: error: particles[0].velocity:",
       "speed 1e+09 m/s is out of range: a dem scene takes speeds up to 10000 m/s"},
      {"  - {position: [0, 0, 60 um], diameter: 100 um, material: glass, velocity: [0, 0, -1 m/s]}\n",
       "  []\n", ":4:3: error: particles:", "the scene has no particles"},
      {"position: [0, 0, 60 um]", "position: [0, 0, 10 um]", ":4:16: error: particles[0].position:",
       "particle 0 starts overlapping walls[0] by 0.8 of the smaller radius (overlap_limit 0.5)"},
      {"density: 2500", "density: -2500",
       ":2:20: error: materials.glass.density:", "density must be positive"},
      {"poisson: 0.3", "poisson: 0.7",
       ":2:59: error: materials.glass.poisson:", "poisson must be in (-1, 0.5)"},
  };
  for (const auto& c : cases) {
    std::string scene = kScene;
    scene.replace(scene.find(c.from), c.from.size(), c.to);
    write("bad.yaml", scene);
    for (const std::string cmd : {"dem bad.yaml --out res3", "explain bad.yaml"}) {
      const CliResult r = dpiflow_line(cmd);
      EXPECT_EQ(r.code, 2) << cmd << " " << c.to << "\n" << r.err;
      EXPECT_NE(r.err.find("bad.yaml" + c.where), std::string::npos) << cmd << "\n" << r.err;
      EXPECT_NE(r.err.find(c.message), std::string::npos) << cmd << "\n" << r.err;
      EXPECT_FALSE(fs::exists(scratch_dir() / "res3"));
    }
  }
}

TEST(DemCli, ExplainSceneAndWorkflow) {
  write("scene.yaml", kScene);
  CliResult r = dpiflow_line("explain scene.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("[on]  hertz"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[off] vdw"), std::string::npos) << r.out;
  // a workflow: each impact task at its first design point, with the adhesion and drag numbers
  r = dpiflow_line(std::string("explain ") + DPIFLOW_SOURCE_DIR + "/workflows/quickstart.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("task impact (impact, first of 12 points"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("vdw"), std::string::npos) << r.out;
}

}  // namespace
