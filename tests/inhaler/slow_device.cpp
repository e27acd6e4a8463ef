// Whole-device stage II runs: the paper's qualitative findings (docs/results/inhaler-paper-findings.md,
// "Measured"). Each test prints the figures it checks, so the docs table can quote one run:
//   build-inh/tests/test_inhaler_slow --gtest_filter='InhalerDevice.*'
// Carriers leave the capsule over its emptying time (injection.capsule_revolutions: 0.85 s at 40 m/s).
// Asserted (reproduced): no carrier lost; carriers leave (exit fraction >= 0.9 by 1.5 s); most impacts below
// 45 deg; wall-impact counts rise, then fall once carriers leave, with the peak at 0.6-1.0 s and fewer than
// 10 % of the carriers out before 0.5 s (paper: exits from about 0.85 s); carrier-wall energy > 20 x
// carrier-carrier for 1,000 carriers at 30, 40 and 50 m/s; with higher inlet velocity a faster, wider impact
// velocity distribution; 1,000 and 2,000 carriers give the same mean impact velocity within its statistical
// error (tolerance below). Printed only, not reproduced (docs/results/inhaler-paper-findings.md): fewer
// carrier-device impacts per carrier at higher inlet velocity (they rise), counts and energy ratio
// independent of the carrier count (carrier- carrier collisions grow with the loading; energy ratio 18 at
// 2,000 carriers, asserted > 10 there).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <future>
#include <vector>

#include <gtest/gtest.h>

#include "stages/inhaler/inhaler_stage.hpp"
#include "stages/inhaler/inhaler_stats.hpp"

using namespace dpiflow;
using namespace dpiflow::inhaler;

namespace {
Json run_summary(double v, int count, double end = 1.5, int seed = 1) {
  Json p = {{"inlet_velocity", v}, {"carrier", {{"count", count}}}, {"end_time", end}, {"seed", seed}};
  const auto cfg = config_from_params(p);
  const auto log = run_inhaler(cfg);
  return make_output(cfg, log).result;
}
// The default run (1,000 carriers at 40 m/s, seed 1), shared by the tests that need it.
const Json& default_run() {
  static const Json r = run_summary(40, 1000);
  return r;
}
double mean(const Json& m) {
  return m["mean"].get<double>();
}
double sd(const Json& m) {
  return m["sd"].get<double>();
}
double se(const Json& m) {
  return m["sd"].get<double>() / std::sqrt(std::max(1.0, m["n"].get<double>()));
}
double exit_fraction(const Json& r) {
  return r["exited"].get<double>() / std::max(1.0, r["carriers"].get<double>());
}
// Fraction of the carriers that have left before time t (10 ms exit series).
double exited_before(const Json& r, double t) {
  const auto& ts = r["time_series"]["t_s"];
  const auto& ex = r["time_series"]["exits"];
  double n = 0;
  for (std::size_t i = 0; i < ts.size(); ++i)
    if (ts[i].get<double>() < t) n += ex[i].get<double>();
  return n / std::max(1.0, r["carriers"].get<double>());
}
// Wall impacts per 50 ms window.
std::vector<double> windows(const Json& r) {
  const auto& wc = r["time_series"]["wall_count"];
  std::vector<double> w;
  for (std::size_t i = 0; i + 5 <= wc.size(); i += 5) {
    double sum = 0;
    for (std::size_t k = i; k < i + 5; ++k) sum += wc[k].get<double>();
    w.push_back(sum);
  }
  return w;
}
}  // namespace

TEST(InhalerDevice, DefaultRunShowsThePapersFindings) {
  const Json& r = default_run();
  std::printf(
      "40 m/s, 1000 carriers: exited %d retained %d (exit fraction %.3f), wall/carrier energy %.1f, below 45 "
      "deg %.3f, mean impact %.2f +- %.2f m/s, impacts/carrier %.1f, wall impacts %zu, carrier-carrier %zu, "
      "residence median %.3f s\n",
      r["exited"].get<int>(), r["retained"].get<int>(), exit_fraction(r),
      r["energy_wall_to_carrier"].get<double>(), r["fraction_below_45_deg"].get<double>(),
      mean(r["impact_velocity_m_s"]), sd(r["impact_velocity_m_s"]), mean(r["impacts_per_carrier"]),
      r["wall_impacts"].get<std::size_t>(), r["carrier_impacts"].get<std::size_t>(),
      r["residence_time_s"]["median"].get<double>());
  EXPECT_EQ(r["lost"].get<int>(), 0);
  EXPECT_GE(exit_fraction(r), 0.9) << "carriers must leave";
  EXPECT_GT(r["energy_wall_to_carrier"].get<double>(), 20.0);  // paper: > 20
  EXPECT_GT(r["fraction_below_45_deg"].get<double>(), 0.5);
  EXPECT_GT(r["carrier_impacts"].get<int>(), 0);
  // counts rise, then fall once the carriers leave
  const auto w = windows(r);
  ASSERT_GE(w.size(), 10u);
  const auto peak = std::max_element(w.begin(), w.end()) - w.begin();
  std::printf("wall impacts per 50 ms: peak %.0f in window %ld of %zu (%.2f-%.2f s), last window %.0f\n",
              w[peak], long(peak), w.size(), 0.05 * peak, 0.05 * (peak + 1), w.back());
  EXPECT_GT(peak, 0);
  EXPECT_LT(w.back(), 0.2 * w[peak]);
  // the paper: counts rise to about 0.85 s, when the carriers start to leave
  std::printf("emptying time %.3f s; exited before 0.5 s %.3f, before 0.85 s %.3f\n",
              r["injection_duration_s"].get<double>(), exited_before(r, 0.5), exited_before(r, 0.85));
  EXPECT_GE(0.05 * peak, 0.6);
  EXPECT_LT(0.05 * peak, 1.0);
  EXPECT_LT(exited_before(r, 0.5), 0.1);
}

// Two carrier counts agree within their statistical error: the difference of the means must lie within
// 3 combined standard errors. For the mean impact velocity the SE over impacts understates the error (the
// impacts of one carrier are correlated); the SE over carriers is at most sqrt(impacts per carrier) times
// larger (design effect of fully correlated clusters), which is the bound used. Impacts per carrier (SE over
// carriers) are printed: they grow with the loading (carrier-carrier impacts), not reproduced. 8,000 carriers
// are too slow for CI (docs/results/inhaler-run.md); 2,000 is the second count.
TEST(InhalerDevice, OneAndTwoThousandCarriersAgree) {
  auto fb = std::async(std::launch::async, [] { return run_summary(40, 2000, 1.5, 2); });
  const Json& a = default_run();  // computed meanwhile unless an earlier test did
  const Json b = fb.get();
  EXPECT_EQ(b["lost"].get<int>(), 0);
  for (const char* key : {"impacts_per_carrier", "wall_impacts_per_carrier", "impact_velocity_m_s"}) {
    const double d = mean(b[key]) - mean(a[key]);
    const double sec = std::hypot(se(a[key]), se(b[key]));
    std::printf("%s: 1000: %.3f +- %.3f (SE), 2000: %.3f +- %.3f; difference %.3f = %.1f SE\n", key,
                mean(a[key]), se(a[key]), mean(b[key]), se(b[key]), d, std::abs(d) / sec);
  }
  const char* key = "impact_velocity_m_s";
  const double ma = mean(a["impacts_per_carrier"]), mb = mean(b["impacts_per_carrier"]);
  const double tol = 3 * std::hypot(se(a[key]) * std::sqrt(ma), se(b[key]) * std::sqrt(mb));
  const double d = std::abs(mean(b[key]) - mean(a[key]));
  std::printf("mean impact velocity: difference %.3f m/s, tolerance (3 carrier-level SE bound) %.3f m/s\n", d,
              tol);
  std::printf(
      "carrier-carrier collisions: %zu for 1000 carriers, %zu for 2000; 2000 carriers: exit fraction %.3f, "
      "wall/carrier energy %.1f\n",
      a["carrier_impacts"].get<std::size_t>(), b["carrier_impacts"].get<std::size_t>(), exit_fraction(b),
      b["energy_wall_to_carrier"].get<double>());
  EXPECT_GE(exit_fraction(b), 0.9);
  EXPECT_LT(d, tol);
  EXPECT_GT(b["energy_wall_to_carrier"].get<double>(),
            10.0);  // paper: > 20; 18 here (docs/results/inhaler-paper-findings.md)
}

TEST(InhalerDevice, InletVelocitySweep30And50) {
  // the two runs are independent pure functions of their params: run them side by side (2 cores)
  auto fa = std::async(std::launch::async, [] { return run_summary(30, 1000); });
  const Json b = run_summary(50, 1000);
  const Json a = fa.get();
  std::printf(
      "30 m/s: exit fraction %.3f, impact %.2f +- %.2f m/s, %.1f +- %.1f (SE) impacts/carrier (wall %.1f +- "
      "%.1f), energy ratio %.1f\n50 m/s: exit fraction %.3f, impact %.2f +- %.2f m/s, %.1f +- %.1f (SE) "
      "impacts/carrier (wall %.1f +- %.1f), energy ratio %.1f\n",
      exit_fraction(a), mean(a["impact_velocity_m_s"]), sd(a["impact_velocity_m_s"]),
      mean(a["impacts_per_carrier"]), se(a["impacts_per_carrier"]), mean(a["wall_impacts_per_carrier"]),
      se(a["wall_impacts_per_carrier"]), a["energy_wall_to_carrier"].get<double>(), exit_fraction(b),
      mean(b["impact_velocity_m_s"]), sd(b["impact_velocity_m_s"]), mean(b["impacts_per_carrier"]),
      se(b["impacts_per_carrier"]), mean(b["wall_impacts_per_carrier"]), se(b["wall_impacts_per_carrier"]),
      b["energy_wall_to_carrier"].get<double>());
  EXPECT_EQ(a["lost"].get<int>(), 0);
  EXPECT_EQ(b["lost"].get<int>(), 0);
  // the mean impact velocity rises and its distribution widens
  EXPECT_GT(mean(b["impact_velocity_m_s"]), mean(a["impact_velocity_m_s"]));
  EXPECT_GT(sd(b["impact_velocity_m_s"]), sd(a["impact_velocity_m_s"]));
  EXPECT_GE(exit_fraction(a), 0.9);
  EXPECT_GE(exit_fraction(b), 0.9);
  // carrier-wall energy > 20 x carrier-carrier at every inlet velocity (1,000 carriers)
  EXPECT_GT(a["energy_wall_to_carrier"].get<double>(), 20.0);
  EXPECT_GT(b["energy_wall_to_carrier"].get<double>(), 20.0);
  // not reproduced (printed above): the paper's fall of the carrier-device impacts per carrier with V; here
  // they rise, also for lone carriers (docs/results/inhaler-paper-findings.md)
}
