// The guard stops a run with a diagnostic; the effect table rejects unknown effects with a hint.
#include <gtest/gtest.h>

#include "engine/core/stage.hpp"
#include "stages/dem/timestep.hpp"
#include "tests/dem/scene_helpers.hpp"

namespace dpiflow::dem {
namespace {
using testing::add_floor;
using testing::material;

TEST(Guard, UnknownEffectHasHint) {
  System s;
  try {
    s.set_effects({"hertz", "hertzz"});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'hertz'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(s.set_effects({"hertz", "jkr"}), std::invalid_argument);
  EXPECT_THROW(s.set_effects({"damping"}), std::invalid_argument);
}

TEST(Guard, CreatedOverlappingBeyondLimit) {
  System s;
  const int m = s.materials.add(material(1e8, 0.3, 1490));
  s.particles.add(Vec3(0, 0, 0), 2e-6, 1490, m);
  s.particles.add(Vec3(1.2e-6, 0, 0), 2e-6, 1490, m);  // overlap 0.8 um = 0.8 R
  s.set_effects({"hertz"});
  try {
    s.init(1e-9);
    FAIL();
  } catch (const StageError& e) {
    EXPECT_NE(std::string(e.what()).find("overlap of particle 0 with particle 1"), std::string::npos)
        << e.what();
  }
}

TEST(Guard, EnergyGrowthWithUnstableStep) {
  System s;
  const int m = s.materials.add(material(1e8, 0.3, 1490));
  s.particles.add(Vec3(0, 0, 1e-6 + 1e-9), 2e-6, 1490, m, Vec3(0, 0, -1));
  add_floor(s, m);
  s.set_effects({"hertz"});
  s.options.overlap_limit = 10;                         // let the energy check speak
  const auto ts = choose_time_step(s, 1.0, 0.1, 4e-8);  // ~ 1.5 steps per contact
  EXPECT_FALSE(ts.warnings.empty());
  s.init(ts.dt);
  s.options.guard_interval = 1;
  EXPECT_THROW(s.run(200), StageError);
}

TEST(Guard, PassedThroughWall) {
  System s;
  const int m = s.materials.add(material(1e8, 0.3, 1490));
  s.particles.add(Vec3(0, 0, 1e-6 + 1e-9), 2e-6, 1490, m, Vec3(0, 0, -100));
  add_floor(s, m);
  s.set_effects({"hertz", "damping"});
  s.options.overlap_limit = 100;
  s.options.guard_interval = 10;
  s.init(5e-8);  // the particle crosses the plane in one step
  try {
    s.run(20);
    FAIL();
  } catch (const StageError& e) {
    EXPECT_NE(std::string(e.what()).find("passed through wall 'floor'"), std::string::npos) << e.what();
  }
}

TEST(Guard, NonFiniteValue) {
  System s;
  const int m = s.materials.add(material(1e8, 0.3, 1490));
  s.particles.add(Vec3(0, 0, 0), 2e-6, 1490, m);
  s.set_effects({"gravity"});
  s.init(1e-9);
  s.particles.v[0].x() = std::nan("");
  EXPECT_THROW(s.guard(), StageError);
}

}  // namespace
}  // namespace dpiflow::dem
