// The force loop's lanes (stages/dem/force_lanes.hpp), four (AVX2), eight and sixteen (AVX-512) at a time,
// against the scalar loop: a coated carrier hitting a floor, run with each width and without, must end in
// the same state to the last bit, for each effect combination the lanes cover, with the fixed and the
// adaptive step. The scene has what makes the lanes hand a batch back or skip a drug: drugs of a second size
// (another memo key), contacts that break (histories to release), drugs pinched into the floor (embedded,
// then skipped), drugs in van der Waals range without touching and beyond the range, and tangential springs
// in stick and in slip.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "stages/dem/flow/simple_flows.hpp"
#include "stages/dem/timestep.hpp"
#include "tests/dem/scene_helpers.hpp"

namespace dpiflow::dem {
namespace {
using testing::add_floor;
using testing::material;

// 100 um carrier (E = 1e8 Pa) with 600 drugs around it at gaps from 40 nm of overlap to 160 nm apart, and
// 400 more on top of them,
// 15 m/s at 45 deg towards the floor from 0.3 um above it, random drug velocities and spins on top.
void coated_carrier(System& s, const std::vector<std::string>& effects, bool adaptive) {
  // Hamaker 3e-20 J for vdW, surface energy 0.05 J/m^2 for JKR
  const int mc = s.materials.add(material(1e8, 0.3, 1590, 0.4, 0.3, 0.3, 3e-20, 0.02, 0.05));
  const int md = s.materials.add(material(1e8, 0.3, 1490, 0.4, 0.3, 0.3, 3e-20, 0.02, 0.05));
  const int mw = s.materials.add(material(1e8, 0.3, 2500, 0.4, 0.3, 0.3, 3e-20, 0.02, 0.05));
  const double rc = 50e-6, rd = 1e-6;
  const Vec3 c(0, 0, rc + 0.3e-6);
  const Vec3 v(15 * std::cos(std::numbers::pi / 4), 0, -15 * std::sin(std::numbers::pi / 4));
  s.particles.add(c, 2 * rc, 1590, mc, v);
  // one drug on the axis above the carrier, moving with it: no tangential motion at all in the first step
  // (Mindlin's spring stays zero: its own branch)
  s.particles.add(c + Vec3(0, 0, rc + rd - 10e-9), 2 * rd, 1490, md, v);
  // a drug away from the carrier, 30 nm above the floor, at 12 m/s towards it: a wall contact that ends, the
  // drug leaving the wall's range (its history released)
  s.particles.add(Vec3(200e-6, 0, rd + 30e-9), 2 * rd, 1490, md, Vec3(0, 0, -12));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = 600;
  for (int k = 0; k < n; ++k) {
    // a Fibonacci layout over the whole surface
    const double zc = -1 + 2 * (k + 0.5) / n;
    const double phi = k * std::numbers::pi * (3 - std::sqrt(5.0));
    const double rho = std::sqrt(1 - zc * zc);
    const Vec3 dir(rho * std::cos(phi), rho * std::sin(phi), zc);
    // a run of drugs (k in [200, 240)) of one size, all in range and none stacked: whole batches of eight
    // for the carrier's lanes (the large body's share summed in order over all eight)
    const bool run_of_one = k >= 200 && k < 240;
    const double r = (k % 9 == 4 && !run_of_one) ? 1.2 * rd : rd;  // a second size: another memo key
    const double gap =
        run_of_one ? -30e-9 + 60e-9 * (0.5 + 0.5 * u(rng)) : -40e-9 + 200e-9 * (0.5 + 0.5 * u(rng));
    // the band below (k in [400, 440)) starts in contact: without adhesion (no vdW range) a contact that
    // ends leaves the carrier's range in the same step (its history released by the range pass)
    const double gap_band = (k >= 400 && k < 440) ? -20e-9 : gap;
    const Vec3 pos = c + (rc + r + gap_band) * dir;
    if (pos.z() < r + 0.05e-6) continue;
    const Vec3 dv(u(rng), u(rng), u(rng));  // up to 0.17 m/s relative to the carrier
    const Vec3 w(2e5 * u(rng), 2e5 * u(rng), 2e5 * u(rng));
    // a band on the upper half leaves the carrier at 0.5-1 m/s, one drug after another (contacts released
    // beyond the range, also of the last drug of a batch whose other three have gone)
    const Vec3 away = (k >= 400 && k < 440) ? Vec3((0.5 + 0.0125 * (k - 400)) * dir) : Vec3::Zero();
    s.particles.add(pos, 2 * r, 1490, md, v + 0.1 * dv + away, w);
    if (k % 3 == 0 || run_of_one) continue;
    // a second drug on top of two in three: drug-drug pairs, from 40 nm of overlap to 160 nm apart
    const double gap2 = -40e-9 + 200e-9 * (0.5 + 0.5 * u(rng));
    const Vec3 side(u(rng), u(rng), u(rng));
    const Vec3 tilt = (dir + 0.3 * (side - side.dot(dir) * dir)).normalized();
    const Vec3 dv2(u(rng), u(rng), u(rng));
    const Vec3 pos2 = pos + (2 * r + gap2) * tilt;
    if (pos2.z() > r + 0.05e-6) s.particles.add(pos2, 2 * r, 1490, md, v + 0.1 * dv2, -w);
  }
  add_floor(s, mw);
  // stage I's air: a shear layer, 20 m/s at 1 mm (drag, when the effects name it)
  s.options.body.flow = std::make_shared<LinearShearFlow>(Vec3(20, 0, 0), Vec3::Zero(), Vec3::UnitZ(), 1e-3);
  s.set_effects(effects);
  s.materials.finalize();
  const TimeStep ts = choose_time_step(s, 15.0);
  if (adaptive) {
    s.options.adaptive.cap = ts.dt;
    s.options.adaptive.hertz_coefficient = ts.hertz_coefficient;
  }
  s.init(ts.dt);
}

std::vector<double> state(const System& s) {
  std::vector<double> out;
  const auto& P = s.particles;
  for (std::size_t i = 0; i < P.size(); ++i)
    for (const auto* a : {&P.x, &P.v, &P.w})
      for (int c = 0; c < 3; ++c) out.push_back((*a)[i][c]);
  out.push_back(s.time());
  out.push_back(s.dt());
  return out;
}

struct Outcome {
  std::vector<double> state;
  std::uint64_t histories = 0;
  long lane_batches = 0, wide_batches = 0, paired_batches = 0;
  int width = 0;  // the lanes the system took (the option and what the CPU has)
  int embedded = 0;
  long steps = 0;
};

Outcome run(const std::vector<std::string>& effects, bool adaptive, int lanes, long steps) {
  System s;
  s.options.lanes = lanes;
  coated_carrier(s, effects, adaptive);
  s.run(steps);
  return {state(s),
          s.history_checksum(),
          s.stats().lane_batches,
          s.stats().wide_lane_batches,
          s.stats().paired_lane_batches,
          s.lane_width(),
          s.embedded_count(),
          s.stats().steps};
}

bool cpu_has_avx2() {
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

void expect_same_bits(const Outcome& scalar, const Outcome& lanes, int width) {
  ASSERT_EQ(scalar.state.size(), lanes.state.size());
  std::size_t differ = 0, first = 0;
  for (std::size_t k = 0; k < scalar.state.size(); ++k)
    if (std::memcmp(&scalar.state[k], &lanes.state[k], sizeof(double)) != 0 && differ++ == 0) first = k;
  EXPECT_EQ(differ, 0u) << width << " lanes: first difference at value " << first << " (particle "
                        << first / 9 << "): " << scalar.state[first] << " against " << lanes.state[first];
  EXPECT_EQ(scalar.embedded, lanes.embedded) << width << " lanes";
  // releases, springs, JKR roots: the contact state too
  EXPECT_EQ(scalar.histories, lanes.histories) << width << " lanes";
  for (double v : lanes.state) ASSERT_TRUE(std::isfinite(v));
}

// The scalar loops against four, eight and sixteen lanes (as far as the CPU has them). min_batches: the
// fewest batches per step that show the lanes did the work (batches of the narrower lanes in a wider run are
// what the wider ones handed back, or the last of the carrier's drugs or of the pairs in range).
void expect_bitwise_equal(const std::vector<std::string>& effects, bool adaptive, long steps,
                          long min_batches = 40) {
  const Outcome scalar = run(effects, adaptive, 0, steps);
  EXPECT_EQ(scalar.lane_batches, 0);
  for (const int width : {4, 8, 16}) {
    const Outcome o = run(effects, adaptive, width, steps);
    if (o.width < width) {
      std::cout << "[ SKIPPED  ] the " << width
                << "-lane comparison: this CPU has no AVX-512 F, DQ, VL and BMI2\n";
      return;
    }
    EXPECT_GT(o.lane_batches, steps * min_batches) << width << " lanes";
    if (width == 4) {
      EXPECT_EQ(o.wide_batches, 0);
    } else {
      EXPECT_GT(o.wide_batches, steps * min_batches / 4) << width << " lanes";
    }
    if (width == 16) {
      EXPECT_GT(o.paired_batches, steps * min_batches / 16) << width << " lanes";
    } else {
      EXPECT_EQ(o.paired_batches, 0) << width << " lanes";
    }
    expect_same_bits(scalar, o, width);
  }
}

class Lanes : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!cpu_has_avx2()) GTEST_SKIP() << "this CPU has no AVX2: the lanes are never taken";
#if defined(__FMA__)
    GTEST_SKIP() << "an -march build with fused multiply-add: the scalar loop's contractions differ from "
                    "the lanes' (only the portable build promises the same bits)";
#endif
  }
};

TEST_F(Lanes, TheImpactStagesEffectsGiveTheScalarLoopsBits) {
  const std::vector<std::string> impact{"hertz", "damping", "mindlin", "rolling", "vdw", "drag", "gravity"};
  expect_bitwise_equal(impact, false, 600);
  expect_bitwise_equal(impact, true, 600);
}

TEST_F(Lanes, AJkrSceneGivesTheScalarLoopsBits) {
  // the Newton root per lane: the same steps, each lane stopping where the scalar solver returns
  expect_bitwise_equal({"jkr", "damping", "mindlin", "drag"}, true, 300);
  expect_bitwise_equal({"jkr", "damping", "mindlin", "rolling"}, false, 300);
}

TEST_F(Lanes, EachSubsetOfTheHertzEffectsGivesTheScalarLoopsBits) {
  expect_bitwise_equal({"hertz"}, true, 300);
  expect_bitwise_equal({"hertz", "vdw"}, false, 300);
  expect_bitwise_equal({"hertz", "damping", "mindlin"}, true, 300);
  // the fixed step: no interaction range beyond contact (the adaptive step's is 0.05 diameters), so a
  // contact that ends leaves the range at once (fewer contacts: fewer batches)
  expect_bitwise_equal({"hertz", "damping", "mindlin"}, false, 300, 4);
  // without adhesion or damping fewer drugs stay in contact here: fewer batches
  expect_bitwise_equal({"hertz", "rolling"}, false, 300, 4);
}

TEST_F(Lanes, TheEnvironmentCapsTheWidth) {
  // DPIFLOW_LANES=0, 4 or 8 caps SystemOptions::lanes for a run (benchmarks compare the paths with it)
  const std::vector<std::string> fx{"hertz", "damping", "mindlin", "vdw"};
  ::setenv("DPIFLOW_LANES", "0", 1);
  const Outcome off = run(fx, false, 8, 20);
  ::setenv("DPIFLOW_LANES", "4", 1);
  const Outcome four = run(fx, false, 8, 20);
  ::setenv("DPIFLOW_LANES", "1", 1);            // on: the widest the option and the CPU allow
  const Outcome eight = run(fx, false, 4, 20);  // the option caps too
  ::setenv("DPIFLOW_LANES", "wide", 1);
  try {
    run(fx, false, 8, 1);
    ADD_FAILURE() << "DPIFLOW_LANES=wide was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("DPIFLOW_LANES must be 0, 4, 8 or 16"), std::string::npos)
        << e.what();
  }
  ::unsetenv("DPIFLOW_LANES");
  EXPECT_EQ(off.width, 0);
  EXPECT_EQ(four.width, 4);
  EXPECT_EQ(eight.width, 4);
  EXPECT_EQ(off.lane_batches, 0);
  EXPECT_GT(four.lane_batches, 0);
  EXPECT_EQ(four.wide_batches, 0);
  EXPECT_EQ(eight.wide_batches, 0);
  expect_same_bits(off, four, 4);
  expect_same_bits(off, eight, 4);
}

TEST_F(Lanes, TheSceneHasWhatTheLanesMustMatch) {
  // the comparisons above only test the hand-back and skip paths if the scene reaches them
  System s;
  coated_carrier(s, {"hertz", "damping", "mindlin", "rolling", "vdw"}, false);
  s.run(600);
  EXPECT_GT(s.stats().lane_handbacks, 600);  // batches handed back (the second size, releases)
  EXPECT_GT(s.embedded_count(), 0);          // pinched drugs, skipped by both paths
  // the bouncing drug (particle 2) touched the floor and left its range
  EXPECT_GT(s.particles.v[2].z(), 0);
  EXPECT_GT(s.particles.x[2].z(), 1e-6 + s.interaction_range());
  int touching = 0, apart = 0, pairs_touching = 0, pairs_apart = 0;
  s.for_each_near(s.interaction_range(), [&](int i, int j, double gap) {
    if (j < 0) return;  // walls
    if (i == 0 || j == 0)
      (gap < 0 ? touching : apart) += 1;
    else
      (gap < 0 ? pairs_touching : pairs_apart) += 1;
  });
  EXPECT_GT(touching, 200);
  EXPECT_GT(apart, 5);
  EXPECT_GT(pairs_touching, 100);
  EXPECT_GT(pairs_apart, 5);
}

}  // namespace
}  // namespace dpiflow::dem
