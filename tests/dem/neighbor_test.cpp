// The neighbour list: complete against brute force after many rebuilds, and blind to a common drift.
#include <random>

#include <gtest/gtest.h>

#include "tests/dem/scene_helpers.hpp"

namespace dpiflow::dem {
namespace {
using testing::material;

TEST(NeighborList, UniformDriftDoesNotRebuild) {
  System s;
  const int m = s.materials.add(material(1e8, 0.3, 1490));
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k)
        s.particles.add(Vec3(i, j, k) * 2.5e-6, 2e-6, 1490, m, Vec3(10.6, 0, -10.6));
  s.particles.add(Vec3(6.25e-6, 6.25e-6, -60e-6), 100e-6, 1590, m, Vec3(10.6, 0, -10.6));  // a big body
  s.set_effects({"hertz", "vdw"});
  s.init(3e-9);
  s.run(2000);  // 6 um drift per axis
  EXPECT_EQ(s.stats().rebuilds, 1);
}

TEST(NeighborList, CompleteAgainstBruteForce) {
  System s;
  const int m = s.materials.add(material(1e8, 0.3, 1490));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 20e-6), vel(-5, 5);
  for (int i = 0; i < 300; ++i) {
    const double d = (i % 3 == 0) ? 3e-6 : 2e-6;
    s.particles.add(Vec3(u(rng), u(rng), u(rng)), d, 1490, m, Vec3(vel(rng), vel(rng), vel(rng)));
  }
  s.set_effects({"vdw"});
  s.options.overlap_limit = 1e9;  // random placement overlaps; only the list is tested
  s.init(2e-9);
  for (int round = 0; round < 5; ++round) {
    s.run(100);
    const double range = s.interaction_range();
    std::size_t listed = 0;
    s.for_each_near(range, [&](int, int, double) { ++listed; });
    std::size_t brute = 0;
    const auto& p = s.particles;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j)
        if ((p.x[i] - p.x[j]).norm() - p.radius[i] - p.radius[j] <= range) ++brute;
    EXPECT_EQ(listed, brute) << "round " << round;
  }
  EXPECT_GT(s.stats().rebuilds, 1);
}

}  // namespace
}  // namespace dpiflow::dem
