// Sweep forms: grid, zip, list, latin_hypercube and lists of blocks; counts, values and reproducibility.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "engine/workflow/lhs.hpp"
#include "fake_stages.hpp"

using namespace dpiflow;

namespace {

std::string wf_with_sweep(const std::string& sweep) {
  return "campaign: s\ntasks:\n  inh:\n    stage: inhaler\n    sweep:\n" + sweep;
}

std::vector<const TaskSpec*> inh(const Workflow& w) {
  return fake::tasks_named(w, "inh");
}

std::set<std::string> keys(const Workflow& w) {
  std::set<std::string> k;
  for (const auto& t : w.tasks) k.insert(t.key);
  return k;
}

}  // namespace

TEST(Sweep, ImplicitAndExplicitGridAreTheSame) {
  const auto a =
      fake::parse(wf_with_sweep("      carrier.diameter: [70 um, 100 um, 130 um]\n"
                                "      inlet_velocity: [30, 40, 50, 60]\n"));
  const auto b =
      fake::parse(wf_with_sweep("      grid:\n        inlet_velocity: [30, 40, 50, 60]\n"
                                "        carrier.diameter: [70 um, 100 um, 130 um]\n"));
  EXPECT_EQ(inh(a).size(), 12u);
  EXPECT_EQ(keys(a), keys(b));
}

TEST(Sweep, ZipPairsElementwise) {
  const auto w =
      fake::parse(wf_with_sweep("      zip:\n        carrier.diameter: [70 um, 100 um, 130 um]\n"
                                "        inlet_velocity: [30, 40, 50]\n"));
  const auto t = inh(w);
  ASSERT_EQ(t.size(), 3u);
  std::set<std::pair<double, double>> pairs;
  for (const auto* x : t) pairs.emplace(x->labels.at("carrier.diameter"), x->labels.at("inlet_velocity"));
  EXPECT_EQ(pairs, (std::set<std::pair<double, double>>{{7e-5, 30}, {1e-4, 40}, {1.3e-4, 50}}));
}

TEST(Sweep, ExplicitListOfPoints) {
  const auto w =
      fake::parse(wf_with_sweep("      list:\n"
                                "        - {carrier.diameter: 70 um, inlet_velocity: 30}\n"
                                "        - {carrier.diameter: 100 um}\n"
                                "        - {carrier.diameter: 130 um, flow_rate: 30 L/min}\n"));
  const auto t = inh(w);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0]->labels.size(), 2u);
  EXPECT_EQ(t[1]->labels.size(), 1u);                                  // a point labels only what it sets
  EXPECT_DOUBLE_EQ(t[1]->params["inlet_velocity"].get<double>(), 40);  // the default
  EXPECT_DOUBLE_EQ(t[2]->params["flow_rate"].get<double>(), 5e-4);
}

TEST(Sweep, ListOfBlocksIsTheirProduct) {
  const auto w =
      fake::parse(wf_with_sweep("      - zip: {carrier.diameter: [70 um, 100 um], inlet_velocity: [30, 40]}\n"
                                "      - grid: {seed: [1, 2, 3]}\n"
                                "      - list: [{flow_rate: 30 L/min}, {flow_rate: 60 L/min}]\n"));
  EXPECT_EQ(inh(w).size(), 2u * 3 * 2);
  std::set<std::string> labels;
  for (const auto* t : inh(w)) labels.insert(t->labels.dump());
  EXPECT_EQ(labels.size(), 12u);
}

TEST(Sweep, LatinHypercubeIsSeededStratifiedAndOrderFree) {
  const std::string a = wf_with_sweep(
      "      latin_hypercube:\n        samples: 20\n        seed: 7\n"
      "        ranges: {inlet_velocity: [20 m/s, 60 m/s], carrier.diameter: [50 um, 150 um]}\n");
  const std::string reordered = wf_with_sweep(
      "      latin_hypercube:\n        ranges: {carrier.diameter: [0.05 mm, 0.15 mm], inlet_velocity: [72 "
      "km/h, 60]}\n"
      "        seed: 7\n        samples: 20\n");
  const std::string other_seed = wf_with_sweep(
      "      latin_hypercube:\n        samples: 20\n        seed: 8\n"
      "        ranges: {inlet_velocity: [20 m/s, 60 m/s], carrier.diameter: [50 um, 150 um]}\n");
  const auto w = fake::parse(a);
  ASSERT_EQ(inh(w).size(), 20u);
  EXPECT_EQ(keys(w), keys(fake::parse(a)));          // reproducible
  EXPECT_EQ(keys(w), keys(fake::parse(reordered)));  // key order and units do not matter
  const auto w8 = keys(fake::parse(other_seed));
  for (const auto& k : keys(w)) EXPECT_EQ(w8.count(k), 0u);  // another seed, other points
  // one sample in each of the 20 strata of each range
  std::set<int> sv, sd;
  for (const auto* t : inh(w)) {
    const double v = t->labels.at("inlet_velocity"), d = t->labels.at("carrier.diameter");
    EXPECT_GE(v, 20);
    EXPECT_LT(v, 60);
    sv.insert(static_cast<int>((v - 20) / 40 * 20));
    sd.insert(static_cast<int>((d - 50e-6) / 100e-6 * 20));
  }
  EXPECT_EQ(sv.size(), 20u);
  EXPECT_EQ(sd.size(), 20u);
}

TEST(Sweep, LatinHypercubeGeneratorIsPinned) {
  // splitmix64 reference output for seed 0 (Vigna's reference implementation)
  wf::SplitMix64 r(0);
  EXPECT_EQ(r.next(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(r.next(), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(r.next(), 0x06c45d188009454fULL);
  const auto u = wf::latin_hypercube(5, 2, 42);
  for (std::size_t d = 0; d < 2; ++d) {
    std::vector<int> strata;
    for (std::size_t i = 0; i < 5; ++i) strata.push_back(static_cast<int>(u[i][d] * 5));
    std::sort(strata.begin(), strata.end());
    EXPECT_EQ(strata, (std::vector<int>{0, 1, 2, 3, 4}));
  }
  EXPECT_EQ(u, wf::latin_hypercube(5, 2, 42));
}

TEST(Sweep, MaterialSweepAndSingleLevel) {
  const auto w = fake::parse(wf_with_sweep("      carrier.diameter: [100 um]\n"));
  ASSERT_EQ(inh(w).size(), 1u);
  EXPECT_DOUBLE_EQ(inh(w)[0]->labels.at("carrier.diameter").get<double>(), 1e-4);
}
