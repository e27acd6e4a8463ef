// The neighbour list: complete against brute force after many rebuilds, and blind to a common drift.
#include <random>
#include <set>
#include <utility>

#include <gtest/gtest.h>

#include "stages/dem/neighbor_list.hpp"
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

bool cpu_has_avx512() {
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
#else
  return false;
#endif
}

// The list the force loop walks: pairs sorted by (i, j), each once, exactly those within the cut-off, their
// (r_i + r_j + range)^2; a rebuild keeps the histories of the pairs still listed (and only those with one).
// With the candidates tested one at a time and, where the CPU has AVX-512, eight at a time.
class NeighborListBuild : public ::testing::TestWithParam<bool> {};

TEST_P(NeighborListBuild, SortedAndCarriesHistories) {
  if (GetParam() && !cpu_has_avx512()) GTEST_SKIP() << "this CPU has no AVX-512 F and VL";
  Particles p;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 12e-6);
  for (int i = 0; i < 200; ++i) p.add(Vec3(u(rng), u(rng), u(rng)), (i % 4 == 0) ? 3e-6 : 2e-6, 1490, 0);
  std::vector<int> members;
  for (int i = 0; i < 200; i += (i % 7 == 3) ? 2 : 1) members.push_back(i);  // not every particle
  const double range = 0.1e-6, skin = 0.5e-6;
  NeighborList list;
  list.configure(range, skin);
  list.set_wide(GetParam());
  list.build(p, members);
  auto check = [&](const char* when) {
    std::size_t brute = 0;
    for (std::size_t a = 0; a < members.size(); ++a)
      for (std::size_t b = a + 1; b < members.size(); ++b) {
        const auto i = static_cast<std::size_t>(members[a]), j = static_cast<std::size_t>(members[b]);
        const double cut = p.radius[i] + p.radius[j] + range + skin;
        if ((p.x[i] - p.x[j]).squaredNorm() < cut * cut) ++brute;
      }
    ASSERT_EQ(list.pi.size(), brute) << when;
    ASSERT_EQ(list.hist.size(), brute) << when;
    for (std::size_t k = 0; k < list.pi.size(); ++k) {
      const auto i = static_cast<std::size_t>(list.pi[k]), j = static_cast<std::size_t>(list.pj[k]);
      EXPECT_LT(i, j) << when;
      const bool ordered = k == 0 || list.pi[k - 1] < list.pi[k] ||
                           (list.pi[k - 1] == list.pi[k] && list.pj[k - 1] < list.pj[k]);
      EXPECT_TRUE(ordered) << when << ": entry " << k << " out of order";
      const double lim = p.radius[i] + p.radius[j] + range;
      EXPECT_EQ(list.cut2[k], lim * lim) << when;
    }
  };
  check("first build");
  ASSERT_GT(list.pi.size(), 50u);
  // a spring on every third pair, keyed by the pair
  auto spring = [](int i, int j) { return 1e-9 * (i + 1) + 1e-12 * j; };
  std::set<std::pair<int, int>> sprung;
  for (std::size_t k = 0; k < list.pi.size(); k += 3) {
    list.hist[k].xi.x() = spring(list.pi[k], list.pj[k]);
    sprung.insert({list.pi[k], list.pj[k]});
  }
  for (auto& x : p.x) x += Vec3(u(rng), u(rng), u(rng)) * 0.05;  // up to 0.6 um each way
  list.build(p, members);
  check("rebuild");
  std::size_t carried = 0;
  for (std::size_t k = 0; k < list.pi.size(); ++k) {
    const bool had = sprung.count({list.pi[k], list.pj[k]}) > 0;
    EXPECT_EQ(list.hist[k].xi.x(), had ? spring(list.pi[k], list.pj[k]) : 0.0)
        << "pair " << list.pi[k] << "-" << list.pj[k];
    carried += had ? 1 : 0;
  }
  EXPECT_GT(carried, 10u);
  EXPECT_LT(carried, sprung.size());  // the moves took some pairs out of the list
}

INSTANTIATE_TEST_SUITE_P(Candidates, NeighborListBuild, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) { return i.param ? "Wide" : "Plain"; });

}  // namespace
}  // namespace dpiflow::dem
