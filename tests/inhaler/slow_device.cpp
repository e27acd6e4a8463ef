// Whole-device stage II runs: the paper's qualitative findings (docs/inhaler.md "What it reproduces").
// Asserted: what the model reproduces (no carrier lost, most impacts below 45 deg, carrier-carrier impacts
// occur). Printed, not asserted, because the current defaults do NOT reproduce them at 1,000 carriers
// (docs/inhaler.md): carriers leaving, wall/carrier energy > 20, counts falling after the peak, count
// independence, and the trends with inlet velocity. Turning those into assertions is the open part of
// issue 5.
#include <algorithm>
#include <cmath>
#include <cstdio>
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
double mean(const Json& m) {
  return m["mean"].get<double>();
}
double se(const Json& m) {
  return m["sd"].get<double>() / std::sqrt(std::max(1.0, m["n"].get<double>()));
}
}  // namespace

TEST(InhalerDevice, DefaultRunShowsThePapersFindings) {
  const Json r = run_summary(40, 1000);
  std::printf(
      "40 m/s, 1000 carriers: exited %d retained %d, wall/carrier energy %.1f, below 45 deg %.3f, "
      "mean impact %.2f m/s, impacts/carrier %.1f, residence median %.3f s\n",
      r["exited"].get<int>(), r["retained"].get<int>(), r["energy_wall_to_carrier"].get<double>(),
      r["fraction_below_45_deg"].get<double>(), mean(r["impact_velocity_m_s"]),
      mean(r["impacts_per_carrier"]), r["residence_time_s"]["median"].get<double>());
  EXPECT_EQ(r["lost"].get<int>(), 0);
  EXPECT_GT(r["fraction_below_45_deg"].get<double>(), 0.5);
  EXPECT_GT(r["carrier_impacts"].get<int>(), 0);
  const auto& wc = r["time_series"]["wall_count"];
  std::vector<double> w;
  for (std::size_t i = 0; i + 5 <= wc.size(); i += 5) {
    double sum = 0;
    for (std::size_t k = i; k < i + 5; ++k) sum += wc[k].get<double>();
    w.push_back(sum);
  }
  const auto peak = std::max_element(w.begin(), w.end()) - w.begin();
  std::printf("wall impacts per 50 ms: peak %.0f in window %ld of %zu, last window %.0f\n", w[peak],
              long(peak), w.size(), w.back());
  const Json s = run_summary(40, 300, 1.5, 2);
  EXPECT_EQ(s["lost"].get<int>(), 0);
  std::printf(
      "300 carriers: mean impact %.2f +- %.2f (SE) m/s, impacts/carrier %.1f +- %.1f; 1000: %.2f +- %.2f, "
      "%.1f +- %.1f\n",
      mean(s["impact_velocity_m_s"]), se(s["impact_velocity_m_s"]), mean(s["impacts_per_carrier"]),
      se(s["impacts_per_carrier"]), mean(r["impact_velocity_m_s"]), se(r["impact_velocity_m_s"]),
      mean(r["impacts_per_carrier"]), se(r["impacts_per_carrier"]));
}

TEST(InhalerDevice, InletVelocitySweep30And50) {
  const Json a = run_summary(30, 300), b = run_summary(50, 300);
  std::printf("exited: %d at 30 m/s, %d at 50 m/s (of 300)\n", a["exited"].get<int>(),
              b["exited"].get<int>());
  std::printf("30 m/s: impact %.2f +- %.2f m/s, %.1f impacts/carrier; 50 m/s: %.2f +- %.2f m/s, %.1f\n",
              mean(a["impact_velocity_m_s"]), a["impact_velocity_m_s"]["sd"].get<double>(),
              mean(a["impacts_per_carrier"]), mean(b["impact_velocity_m_s"]),
              b["impact_velocity_m_s"]["sd"].get<double>(), mean(b["impacts_per_carrier"]));
  EXPECT_EQ(a["lost"].get<int>(), 0);
  EXPECT_EQ(b["lost"].get<int>(), 0);
  // reproduced: the mean impact velocity rises and its distribution widens (not reproduced: fewer impacts)
  EXPECT_GT(mean(b["impact_velocity_m_s"]), mean(a["impact_velocity_m_s"]));
  EXPECT_GT(b["impact_velocity_m_s"]["sd"].get<double>(), a["impact_velocity_m_s"]["sd"].get<double>());
}
