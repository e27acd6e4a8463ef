// Turbulent dispersion by eddy interaction: fluctuation statistics and interaction times.
#include <cmath>

#include <gtest/gtest.h>

#include "stages/dem/effects/turbulent_dispersion.hpp"

using namespace dpiflow::dem;

TEST(TurbulentDispersion, FluctuationsHaveRmsSqrtTwoKOverThree) {
  TurbulentDispersion td;
  Xoshiro256 rng(7);
  FlowSample f;
  f.k = 150;
  f.epsilon = 3e5;
  EddyState s;
  double sum2 = 0, sum = 0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    td.renew(s, f, 5e-3, 10, rng);
    sum += s.u_prime.x();
    sum2 += s.u_prime.squaredNorm();
  }
  const double rms = std::sqrt(sum2 / (3.0 * n));
  EXPECT_NEAR(rms / std::sqrt(2 * f.k / 3), 1.0, 0.02);
  EXPECT_NEAR(sum / n, 0.0, 0.05 * rms);
}

TEST(TurbulentDispersion, InteractionTimeIsTheShorterOfLifetimeAndCrossing) {
  TurbulentDispersion td;
  Xoshiro256 rng(1);
  FlowSample f;
  f.k = 100;
  f.epsilon = 1e5;
  const double te = 0.3 * f.k / f.epsilon;                                  // 3e-4 s
  const double le = std::pow(0.09, 0.75) * std::pow(f.k, 1.5) / f.epsilon;  // 1.64e-4 m
  EddyState s;
  td.renew(s, f, 1e-2, 0.0, rng);  // no slip: the eddy lifetime
  EXPECT_NEAR(s.time_left, te, 1e-15);
  td.renew(s, f, 1e-2, 10.0, rng);  // fast crossing
  const double tc = -1e-2 * std::log(1 - le / (1e-2 * 10));
  EXPECT_NEAR(s.time_left, std::min(te, tc), 1e-15);
  EXPECT_LT(s.time_left, te);
  f.k = 0;
  td.renew(s, f, 1e-2, 10.0, rng);
  EXPECT_EQ(s.u_prime.norm(), 0.0);
}

TEST(TurbulentDispersion, GeneratorIsDeterministic) {
  Xoshiro256 a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next();
    EXPECT_EQ(x, b.next());
    if (i == 0) {
      EXPECT_NE(x, c.next());
    }
  }
  double lo = 1, hi = 0;
  for (int i = 0; i < 10000; ++i) lo = std::min(lo, a.uniform()), hi = std::max(hi, a.uniform());
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
}
