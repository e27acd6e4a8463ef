// The seeded bootstrap: contains the estimate, shrinks with more carriers, same seed same interval.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stages/dispersion/bootstrap.hpp"

namespace dpiflow::dispersion {
namespace {

// n carriers whose fine fraction scatters around 0.2 (a deterministic pseudo-random population)
std::vector<CarrierBalance> population(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<CarrierBalance> out;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = double(rng() >> 11) * 0x1.0p-53;
    CarrierBalance b;
    b.id = std::int64_t(i);
    b.weight = 1;
    b.fine = 0.1 + 0.2 * u;
    b.coarse = 0.1;
    b.deposited = 0.05 + 0.1 * (1 - u);
    b.remaining = 1 - b.fine - b.coarse - b.deposited;
    b.exited = i % 5 != 0;
    out.push_back(b);
  }
  return out;
}

TEST(Bootstrap, QuantileInterpolatesOrderStatistics) {
  std::vector<double> v = {4, 1, 3, 2, 5};
  EXPECT_DOUBLE_EQ(quantile(v, 0.0), 1);
  EXPECT_DOUBLE_EQ(quantile(v, 0.5), 3);
  EXPECT_DOUBLE_EQ(quantile(v, 1.0), 5);
  EXPECT_DOUBLE_EQ(quantile(v, 0.125), 1.5);
}

TEST(Bootstrap, ContainsTheEstimateAndShrinksWithMoreCarriers) {
  double prev_width = 1e9;
  for (std::size_t n : {20u, 200u, 2000u}) {
    const auto pop = population(n, 42);
    const Summary s = summarize(pop);
    const auto ci = bootstrap({pop}, 400, 0.95, 7);
    ASSERT_TRUE(ci.fpf_loaded.valid);
    EXPECT_LE(ci.fpf_loaded.lo, s.fpf_loaded) << n;
    EXPECT_GE(ci.fpf_loaded.hi, s.fpf_loaded) << n;
    EXPECT_LE(ci.device_deposition.lo, s.device_deposition) << n;
    EXPECT_GE(ci.device_deposition.hi, s.device_deposition) << n;
    ASSERT_TRUE(ci.fpf_emitted.valid);
    EXPECT_LE(ci.fpf_emitted.lo, *s.fpf_emitted) << n;
    EXPECT_GE(ci.fpf_emitted.hi, *s.fpf_emitted) << n;
    const double width = ci.fpf_loaded.hi - ci.fpf_loaded.lo;
    EXPECT_GT(width, 0) << n;
    EXPECT_LT(width, 0.6 * prev_width) << n;  // ~ 1/sqrt(n): a factor sqrt(10) per step
    // the width is about 2 * 1.96 * sd / sqrt(n), sd of U(0.1, 0.3) = 0.2/sqrt(12)
    const double expected = 2 * 1.96 * 0.2 / std::sqrt(12.0) / std::sqrt(double(n));
    EXPECT_NEAR(width / expected, 1.0, 0.35) << n;
    prev_width = width;
  }
}

TEST(Bootstrap, DeterministicGivenTheSeed) {
  const auto pop = population(100, 3);
  const auto a = bootstrap({pop}, 300, 0.9, 11);
  const auto b = bootstrap({pop}, 300, 0.9, 11);
  const auto c = bootstrap({pop}, 300, 0.9, 12);
  EXPECT_EQ(a.fpf_loaded.lo, b.fpf_loaded.lo);
  EXPECT_EQ(a.fpf_loaded.hi, b.fpf_loaded.hi);
  EXPECT_EQ(a.fpf_emitted.hi, b.fpf_emitted.hi);
  EXPECT_TRUE(a.fpf_loaded.lo != c.fpf_loaded.lo || a.fpf_loaded.hi != c.fpf_loaded.hi);
}

TEST(Bootstrap, IdenticalCarriersGiveAZeroWidthInterval) {
  auto pop = population(1, 1);
  pop = std::vector<CarrierBalance>(50, pop.front());
  const auto ci = bootstrap({pop}, 200, 0.95, 1);
  EXPECT_DOUBLE_EQ(ci.fpf_loaded.lo, pop.front().fine);
  EXPECT_DOUBLE_EQ(ci.fpf_loaded.hi, pop.front().fine);
}

TEST(Bootstrap, SurfaceRealisationsWidenTheInterval) {
  // realisation 1 and 2 shift every carrier's fine fraction by -/+ 0.05: the interval must include that
  // scatter
  const auto pop = population(2000, 5);
  auto minus = pop, plus = pop;
  for (auto& b : minus) b.fine -= 0.05;
  for (auto& b : plus) b.fine += 0.05;
  const auto carriers_only = bootstrap({pop}, 600, 0.95, 9);
  const auto mixed = bootstrap({pop, minus, plus}, 600, 0.95, 9);
  EXPECT_GT(mixed.fpf_loaded.hi - mixed.fpf_loaded.lo,
            3 * (carriers_only.fpf_loaded.hi - carriers_only.fpf_loaded.lo));
  EXPECT_LT(mixed.fpf_loaded.lo, summarize(pop).fpf_loaded - 0.04);
  EXPECT_GT(mixed.fpf_loaded.hi, summarize(pop).fpf_loaded + 0.04);
}

TEST(Bootstrap, NoSamplesNoInterval) {
  const auto ci = bootstrap({population(10, 1)}, 0, 0.95, 1);
  EXPECT_FALSE(ci.fpf_loaded.valid);
}

}  // namespace
}  // namespace dpiflow::dispersion
