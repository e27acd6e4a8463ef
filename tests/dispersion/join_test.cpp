// The join of paper Eq. 6 against closed forms, conservation and its guards.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/core/stage.hpp"
#include "stages/dispersion/join.hpp"

namespace dpiflow::dispersion {
namespace {

Fractions constant(double fpf, double af, double rpf) {
  Fractions f;
  f.fpf_loaded = fpf;
  f.aerosol_fraction = af;
  f.rpf_loaded = rpf;
  f.dpf_loaded = 1.0 - af - rpf;
  return f;
}

CarrierHistory carrier_with(int n, double dt = 1e-3, bool wall = true) {
  CarrierHistory c;
  c.id = 7;
  c.diameter_m = 100e-6;
  for (int k = 1; k <= n; ++k) c.collisions.push_back({k * dt, k, wall, 10.0, 45.0});
  return c;
}

double balance(const CarrierBalance& b) {
  return b.fine + b.coarse + b.deposited + b.remaining;
}

TEST(Join, ConstantFractionsMatchGeometricSeries) {
  // FPF_loaded = f (1 - r^N) / (1 - r), DPF = d (1 - r^N) / (1 - r), remaining r^N.
  const double f = 0.07, af = 0.2, r = 0.75, d = 1 - af - r;
  const FractionFn fn = [&](double, double, double) { return constant(f, af, r); };
  for (int n : {0, 1, 2, 5, 17, 60}) {
    const auto b = walk_carrier(carrier_with(n), fn, {});
    const double geo = (1 - std::pow(r, n)) / (1 - r);
    EXPECT_NEAR(b.fine, f * geo, 1e-14) << n;
    EXPECT_NEAR(b.coarse, (af - f) * geo, 1e-14) << n;
    EXPECT_NEAR(b.deposited, d * geo, 1e-14) << n;
    EXPECT_NEAR(b.remaining, std::pow(r, n), 1e-14) << n;
    EXPECT_EQ(b.n_impacts, n);
  }
}

TEST(Join, OrderMattersAndIsByTime) {
  // First impact releases half, second releases nothing fine: fine = 0.5*0.5 if the fine one comes first.
  CarrierHistory c;
  c.diameter_m = 1e-4;
  c.collisions = {{2.0, 2, true, 20.0, 90.0}, {1.0, 1, true, 5.0, 90.0}};  // listed out of order
  const FractionFn fn = [](double v, double, double) {
    return v > 10 ? constant(0.0, 0.0, 1.0) /* late fast one: nothing */ : constant(0.5, 0.5, 0.5);
  };
  const auto b = walk_carrier(c, fn, {});
  EXPECT_DOUBLE_EQ(b.fine, 0.5);       // the slow one (t = 1) acts first on R = 1
  EXPECT_DOUBLE_EQ(b.remaining, 0.5);  // then the fast one keeps everything
  const FractionFn swapped = [](double v, double, double) {
    return v > 10 ? constant(0.5, 0.5, 0.5) : constant(0.0, 0.0, 1.0);
  };
  const auto b2 = walk_carrier(c, swapped, {});
  EXPECT_DOUBLE_EQ(b2.fine, 0.5);
  // three impacts where order changes the result: fine fraction of the second depends on R after the first
  CarrierHistory c3;
  c3.diameter_m = 1e-4;
  c3.collisions = {{3.0, 3, true, 7.0, 90.0}, {1.0, 1, true, 5.0, 90.0}, {2.0, 2, true, 6.0, 90.0}};
  const FractionFn by_v = [](double v, double, double) {
    const double rel = v == 5.0 ? 0.1 : v == 6.0 ? 0.4 : 0.8;  // released fraction, all fine
    return constant(rel, rel, 1 - rel);
  };
  const auto b3 = walk_carrier(c3, by_v, {});
  // R: 1 -> 0.9 -> 0.54 -> 0.108; fine = 0.1 + 0.9*0.4 + 0.54*0.8
  EXPECT_NEAR(b3.fine, 0.1 + 0.36 + 0.432, 1e-15);
  EXPECT_NEAR(b3.remaining, 0.108, 1e-15);
}

TEST(Join, MassBalancePerCarrierWithVaryingFractions) {
  // Fractions that vary with (v, theta); the balance must close to 1e-12 whatever the history.
  const FractionFn fn = [](double v, double theta, double) {
    const double af = 0.05 + 0.4 * std::sin(v) * std::sin(v);
    const double dpf = 0.02 + 0.1 * std::cos(theta) * std::cos(theta);
    return constant(af * (0.3 + 0.5 * std::sin(theta) * std::sin(theta)), af, 1.0 - af - dpf);
  };
  for (int n : {1, 10, 1000, 20000}) {
    CarrierHistory c;
    c.diameter_m = 1e-4;
    for (int k = 1; k <= n; ++k) c.collisions.push_back({double(k), k, true, 1.0 + 0.37 * k, 3.0 + 0.11 * k});
    const auto b = walk_carrier(c, fn, {});
    EXPECT_NEAR(balance(b), 1.0, 1e-12) << n;
    EXPECT_GE(b.fine, 0);
    EXPECT_GE(b.coarse, 0);
    EXPECT_GE(b.deposited, 0);
    EXPECT_GE(b.remaining, 0);
  }
}

TEST(Join, LongHistoryStaysFiniteMonotoneAndMayUnderflow) {
  // 12,000 impacts each keeping 90 %: R = 0.9^12000 ~ 1e-549 underflows through the denormals.
  const double r = 0.9;
  const FractionFn fn = [&](double, double, double) { return constant(0.05, 0.08, r); };
  CarrierHistory c = carrier_with(12000);
  // R_k along the way: walk prefixes would be O(n^2); instead check the pieces walk exposes and recompute R_k
  const auto b = walk_carrier(c, fn, {});
  EXPECT_TRUE(std::isfinite(b.remaining));
  EXPECT_GE(b.remaining, 0.0);
  // 0.9^12000 ~ 1e-549 is below the smallest denormal; the product rounds to a few denormal units at most
  // (x * 0.9 rounds back to x once x is 5 units of 4.9e-324), never to garbage
  EXPECT_LT(b.remaining, 1e-321);
  EXPECT_NEAR(b.fine, 0.05 / (1 - r), 1e-12);
  EXPECT_NEAR(balance(b), 1.0, 1e-12);
  EXPECT_EQ(b.n_impacts, 12000);
  // monotone R_k: each prefix keeps less than the one before
  double prev = 1.0;
  for (int n : {1, 10, 100, 1000, 6000, 7000, 7070, 7080, 12000}) {
    const auto p = walk_carrier(carrier_with(n), fn, {});
    EXPECT_LE(p.remaining, prev) << n;
    EXPECT_GE(p.remaining, 0.0) << n;
    EXPECT_FALSE(std::isnan(p.remaining)) << n;
    prev = p.remaining;
  }
  // a denormal R is kept as such (no flush to garbage): 0.9^7000 ~ 2.9e-321
  const auto den = walk_carrier(carrier_with(7000), fn, {});
  EXPECT_GT(den.remaining, 0.0);
  EXPECT_LT(den.remaining, std::numeric_limits<double>::min());
  EXPECT_NEAR(den.remaining / std::pow(0.9, 7000), 1.0, 1e-2);  // denormal: few significant bits left
}

TEST(Join, LongHistoryNearOneKeepsTheBalance) {
  // rpf close to one: 50,000 impacts, R stays O(1e-22), compensated sums keep fine + ... = 1 to 1e-12.
  const double r = 0.999;
  const FractionFn fn = [&](double, double, double) { return constant(0.0004, 0.0007, r); };
  const auto b = walk_carrier(carrier_with(50000), fn, {});
  const double geo = (1 - std::pow(r, 50000)) / (1 - r);
  EXPECT_NEAR(b.fine, 0.0004 * geo, 1e-12);
  EXPECT_NEAR(b.remaining, std::pow(r, 50000), 1e-25);
  EXPECT_NEAR(balance(b), 1.0, 1e-12);
}

TEST(Join, GuardRepairsInconsistentFractions) {
  bool adjusted = false;
  // a surface that dipped below zero / above one near its domain edge
  Fractions bad;
  bad.fpf_loaded = -0.02;
  bad.aerosol_fraction = -0.1;
  bad.dpf_loaded = 0.05;
  bad.rpf_loaded = 1.08;
  auto g = guard_fractions(bad, &adjusted);
  EXPECT_TRUE(adjusted);
  EXPECT_EQ(g.fpf_loaded, 0.0);
  EXPECT_EQ(g.aerosol_fraction, 0.0);
  EXPECT_DOUBLE_EQ(g.dpf_loaded, 0.05);
  EXPECT_DOUBLE_EQ(g.rpf_loaded, 0.95);
  // fpf above the aerosol, aerosol + dpf above one
  bad.fpf_loaded = 0.9;
  bad.aerosol_fraction = 0.8;
  bad.dpf_loaded = 0.4;
  bad.rpf_loaded = -0.3;
  g = guard_fractions(bad, &adjusted);
  EXPECT_TRUE(adjusted);
  EXPECT_NEAR(g.aerosol_fraction + g.dpf_loaded + g.rpf_loaded, 1.0, 1e-15);
  EXPECT_LE(g.fpf_loaded, g.aerosol_fraction);
  EXPECT_GE(g.rpf_loaded, 0.0);
  // consistent fractions pass untouched
  const auto ok = constant(0.1, 0.3, 0.6);
  g = guard_fractions(ok, &adjusted);
  EXPECT_FALSE(adjusted);
  EXPECT_EQ(g.fpf_loaded, 0.1);
  // non-finite: an error, never a silent number
  Fractions nan = ok;
  nan.rpf_loaded = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(guard_fractions(nan, &adjusted), StageError);
}

TEST(Join, GuardedWalkNeverGoesNegative) {
  // A raw function (no SurfaceSet) that goes out of [0, 1] for some impacts: the walk stays within [0, 1].
  const FractionFn wild = [](double v, double, double) {
    Fractions f;
    f.fpf_loaded = 0.3 * std::sin(v);  // negative for half the impacts
    f.aerosol_fraction = 0.5 * std::sin(v);
    f.dpf_loaded = 0.2 * std::cos(v);                        // negative too
    f.rpf_loaded = 1.0 - f.aerosol_fraction - f.dpf_loaded;  // > 1 sometimes
    return f;
  };
  CarrierHistory c;
  c.diameter_m = 1e-4;
  for (int k = 1; k <= 5000; ++k) c.collisions.push_back({double(k), k, true, 0.1 * k, 45.0});
  const auto b = walk_carrier(c, wild, {});
  EXPECT_GT(b.n_guarded, 0);
  EXPECT_GE(b.fine, 0);
  EXPECT_GE(b.coarse, 0);
  EXPECT_GE(b.deposited, 0);
  EXPECT_GE(b.remaining, 0);
  EXPECT_LE(b.remaining, 1);
  EXPECT_NEAR(balance(b), 1.0, 1e-12);
}

TEST(Join, CarrierCollisionsCountOnlyWhenAsked) {
  CarrierHistory c;
  c.diameter_m = 1e-4;
  c.collisions = {{1.0, 1, true, 10, 45}, {2.0, 2, false, 10, 45}, {3.0, 3, true, 10, 45}};
  const FractionFn fn = [](double, double, double) { return constant(0.1, 0.2, 0.5); };
  const auto wall_only = walk_carrier(c, fn, {});
  EXPECT_EQ(wall_only.n_impacts, 2);
  EXPECT_NEAR(wall_only.remaining, 0.25, 1e-15);
  JoinOptions all;
  all.count_carrier_collisions = true;
  const auto with_cc = walk_carrier(c, fn, all);
  EXPECT_EQ(with_cc.n_impacts, 3);
  EXPECT_NEAR(with_cc.remaining, 0.125, 1e-15);
}

TEST(Join, OutOfDomainAndThresholdAreCounted) {
  const FractionFn fn = [](double v, double theta, double) {
    Fractions f = constant(0.1, 0.2, 0.7);
    f.outside_domain = v > 20 || theta < 15;
    if (v < 2) {
      f = constant(0, 0, 1);
      f.below_threshold = true;
    }
    return f;
  };
  CarrierHistory c;
  c.diameter_m = 1e-4;
  c.collisions = {{1, 1, true, 25, 45}, {2, 2, true, 10, 10}, {3, 3, true, 10, 45}, {4, 4, true, 1, 45}};
  const auto b = walk_carrier(c, fn, {});
  EXPECT_EQ(b.n_out_of_domain, 2);
  EXPECT_EQ(b.n_below_threshold, 1);
  const auto s = summarize({b, b});
  EXPECT_EQ(s.n_out_of_domain, 4);
  EXPECT_EQ(s.n_below_threshold, 2);
  EXPECT_EQ(s.n_collisions, 8);
}

TEST(Summary, WeightedByDrugLoadAndEmittedDefinition) {
  // Two carriers: 50 um exits with fine 0.2, 100 um is retained with fine 0.1. Loads ~ D^3: 1 : 8.
  CarrierBalance small;
  small.diameter_m = 50e-6;
  small.weight = std::pow(50.0, 3);
  small.fine = 0.2;
  small.coarse = 0.1;
  small.deposited = 0.3;
  small.remaining = 0.4;
  small.exited = true;
  CarrierBalance big = small;
  big.diameter_m = 100e-6;
  big.weight = std::pow(100.0, 3);
  big.fine = 0.1;
  big.coarse = 0.2;
  big.deposited = 0.1;
  big.remaining = 0.6;
  big.exited = false;
  const auto s = summarize({small, big});
  EXPECT_NEAR(s.fpf_loaded, (1 * 0.2 + 8 * 0.1) / 9, 1e-15);
  EXPECT_NEAR(s.device_deposition, (1 * 0.3 + 8 * 0.1) / 9, 1e-15);
  EXPECT_NEAR(s.on_carriers_exit, 0.4 / 9, 1e-15);
  EXPECT_NEAR(s.on_carriers_retained, 8 * 0.6 / 9, 1e-15);
  // emitted = loaded - device deposition - drug on retained carriers
  EXPECT_NEAR(s.emitted, 1 - s.device_deposition - s.on_carriers_retained, 1e-15);
  ASSERT_TRUE(s.fpf_emitted);
  EXPECT_NEAR(*s.fpf_emitted, s.fpf_loaded / s.emitted, 1e-15);
  EXPECT_NEAR(
      s.fpf_loaded + s.coarse_aerosol + s.device_deposition + s.on_carriers_exit + s.on_carriers_retained,
      1.0, 1e-15);
  EXPECT_EQ(s.n_exited, 1);
  EXPECT_EQ(s.n_retained, 1);
}

TEST(Summary, WeightsFollowTheLoadExponent) {
  JoinOptions opt;
  CarrierHistory a = carrier_with(0);
  a.diameter_m = 70e-6;
  EXPECT_NEAR(walk_carrier(a, nullptr, opt).weight, std::pow(70.0, 3), 1e-9);
  opt.load_exponent = 2;
  EXPECT_NEAR(walk_carrier(a, nullptr, opt).weight, std::pow(70.0, 2), 1e-9);
  opt.load_exponent = 0;
  EXPECT_EQ(walk_carrier(a, nullptr, opt).weight, 1.0);
}

TEST(Summary, NothingEmittedLeavesFpfEmittedUndefined) {
  CarrierBalance b;
  b.weight = 1;
  b.deposited = 1;
  b.remaining = 0;
  const auto s = summarize({b});
  EXPECT_FALSE(s.fpf_emitted);
  EXPECT_EQ(s.emitted, 0.0);
}

}  // namespace
}  // namespace dpiflow::dispersion
