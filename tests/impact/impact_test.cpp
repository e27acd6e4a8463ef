// The coating prerequisite and the impact stage, called directly (spec.run), on the smallest scenes.
#include <cmath>

#include <gtest/gtest.h>

#include "engine/core/registry.hpp"
#include "stages/dem/analysis/classify.hpp"
#include "stages/dem/geometry/plane_wall.hpp"
#include "stages/impact/impact_model.hpp"
#include "stages/impact/impact_params.hpp"
#include "stages/impact/impact_stages.hpp"
#include "stages/impact/register.hpp"
#include "tests/impact/impact_helpers.hpp"

namespace dpiflow::impact {
namespace {
using testing::small_impact;

TEST(Impact, DrugCountFromVolumeRatio) {
  // docs/physics-stage1.md section 5 step 1: 70 um -> 686, 100 um -> 2000, 130 um -> 4394
  EXPECT_EQ(default_drug_count(70e-6, 2e-6), 686);
  EXPECT_EQ(default_drug_count(100e-6, 2e-6), 2000);
  EXPECT_EQ(default_drug_count(130e-6, 2e-6), 4394);
  EXPECT_EQ(impact_config(small_impact()).coating.drug_count, 16);
  Json p = small_impact();
  p["carrier"]["diameter"] = 100e-6;
  p["drug_fraction_scale"] = 0.1;
  EXPECT_EQ(impact_config(p).coating.drug_count, 200);
}

TEST(Impact, RegistersThreeStages) {
  StageRegistry r;
  register_impact_stages(r);
  ASSERT_NE(r.find("impact"), nullptr);
  ASSERT_NE(r.find("coating"), nullptr);
  ASSERT_NE(r.find("dem"), nullptr);
  const auto* s = r.find("impact");
  ASSERT_TRUE(s->prerequisite.has_value());
  EXPECT_EQ(s->prerequisite->stage, "coating");
  std::vector<std::string> views;
  for (const auto& v : s->views) views.push_back(v.name);
  EXPECT_EQ(views, (std::vector<std::string>{"impact", "fragment", "impact_series"}));
  EXPECT_TRUE(s->presets["materials"].contains("lactose"));
  EXPECT_TRUE(s->presets["materials"].contains("salbutamol"));
}

TEST(Coating, DerivedParamsIgnoreTheImpactConditions) {
  Json a = small_impact(5, 30, 0), b = small_impact(20, 90, 3);
  EXPECT_EQ(coating_params_from_impact(a), coating_params_from_impact(b));
  Json c = small_impact();
  c["drug"]["hamaker"] = 1e-19;
  EXPECT_NE(coating_params_from_impact(a), coating_params_from_impact(c));
}

TEST(Coating, EveryDrugAdheresAndTheRunIsReproducible) {
  const CoatingConfig cfg = coating_config(coating_params_from_impact(small_impact()));
  const CoatedState a = coat(cfg), b = coat(cfg);
  ASSERT_EQ(a.drugs.size(), 16u);
  EXPECT_TRUE(a.settled);
  EXPECT_LT(a.max_speed, 1e-4);
  for (std::size_t i = 0; i < a.drugs.size(); ++i) EXPECT_EQ(a.drugs[i], b.drugs[i]);
  // each drug touches the carrier or another drug (gap <= h_min), and nothing overlaps grossly
  for (std::size_t i = 0; i < a.drugs.size(); ++i) {
    double nearest = a.drugs[i].norm() - a.carrier_radius - a.drug_radius;
    for (std::size_t j = 0; j < a.drugs.size(); ++j)
      if (j != i) nearest = std::min(nearest, (a.drugs[i] - a.drugs[j]).norm() - 2 * a.drug_radius);
    EXPECT_LE(nearest, cfg.h_min) << "drug " << i;
    EXPECT_GT(nearest, -0.05 * a.drug_radius) << "drug " << i;
  }
}

TEST(Impact, SmallRunIsConsistentAndPure) {
  StageRegistry r;
  register_impact_stages(r);
  const StageSpec* s = r.find("impact");
  StageInput in;
  in.params = small_impact();
  testing::NullContext ctx;
  const StageOutput o1 = s->run(in, ctx);
  const StageOutput o2 = s->run(in, ctx);
  EXPECT_EQ(o1.result, o2.result);  // a pure function of its params
  const Json& r1 = o1.result;
  EXPECT_TRUE(all_finite(r1));
  EXPECT_EQ(r1["end_reason"], "stable");
  EXPECT_NEAR(
      r1["aerosol_fraction"].get<double>() + r1["rpf_loaded"].get<double>() + r1["dpf_loaded"].get<double>(),
      1.0, 1e-12);
  EXPECT_LE(r1["fpf_loaded"].get<double>(), r1["aerosol_fraction"].get<double>() + 1e-12);
  EXPECT_GT(r1["first_contact_s"].get<double>(), 0);
  // every sample: the three fractions add up to one
  const Rows& series = o1.tables.at("impact_series_row");
  ASSERT_GT(series.data.size(), 5u);
  for (const auto& row : series.data)
    EXPECT_NEAR(row[1].get<double>() + row[2].get<double>() + row[3].get<double>(), 1.0, 1e-12);
  // fragments add up to the airborne count
  int n = 0;
  for (const auto& row : o1.tables.at("impact_fragment").data) n += row[0].get<int>();
  EXPECT_EQ(n, std::lround(r1["aerosol_fraction"].get<double>() * 16));
  // the same through the prerequisite's result
  const StageSpec* c = r.find("coating");
  StageInput cin;
  cin.params = s->prerequisite->derive(in.params);
  const StageOutput co = c->run(cin, ctx);
  UpstreamInput up;
  up.stage = "coating";
  up.result = co.result;
  in.upstream.push_back(up);
  EXPECT_EQ(s->run(in, ctx).result, o1.result);
}

TEST(Impact, AdaptiveStepIsPureAndReportsItsSteps) {
  StageRegistry r;
  register_impact_stages(r);
  const StageSpec* s = r.find("impact");
  StageInput in;
  in.params = small_impact();
  in.params["dt_rule"] = "adaptive";
  testing::NullContext ctx;
  const StageOutput o1 = s->run(in, ctx);
  EXPECT_EQ(s->run(in, ctx).result, o1.result);
  const Json& j = o1.result;
  EXPECT_TRUE(all_finite(j));
  EXPECT_EQ(j["end_reason"], "stable");
  const double dt = j["dt_s"].get<double>(), lo = j["dt_min_s"].get<double>(),
               hi = j["dt_max_s"].get<double>();
  EXPECT_NEAR(dt, j["end_time_s"].get<double>() / j["steps"].get<double>(), 1e-12 * dt);  // the mean step
  EXPECT_LT(lo, dt);
  EXPECT_LT(dt, hi);
  // one classification per sample_interval (1 us), as with the fixed step
  const auto& series = o1.tables.at("impact_series_row").data;
  ASSERT_GT(series.size(), 2u);
  EXPECT_NEAR(series[1][0].get<double>(), 1e-6, 0.5 * hi);
}

// Every drug is in exactly one class at every sample; the classification matches an independent flood fill.
TEST(Classify, EveryDrugInExactlyOneClassAtEverySample) {
  ImpactConfig cfg = impact_config(small_impact(2, 60, 1));
  const CoatedState coated = coat(cfg.coating);
  // re-run the impact step by step with our own classifier without hysteresis, compared with a flood fill
  dem::System s;
  const int mc = s.materials.add(to_material(cfg.coating.carrier, "c"));
  const int md = s.materials.add(to_material(cfg.coating.drug, "d"));
  const int mw = s.materials.add(to_material(cfg.wall, "w"));
  const Vec3 v0(2 * std::cos(M_PI / 3), 0, -2 * std::sin(M_PI / 3));
  s.particles.add(Vec3(0, 0, 13e-6), 20e-6, cfg.coating.carrier.density, mc, v0);
  std::vector<int> drugs;
  for (const auto& x : coated.drugs)
    drugs.push_back(
        static_cast<int>(s.particles.add(Vec3(0, 0, 13e-6) + x, 2e-6, cfg.coating.drug.density, md, v0)));
  s.add_wall(std::make_shared<dem::PlaneWall>(Vec3::Zero(), Vec3::UnitZ()), mw, "wall");
  s.set_effects({"hertz", "damping", "mindlin", "rolling", "vdw"});
  s.init(2e-9);
  dem::Classifier cl(0, drugs, 0.4e-9, 0.0);
  for (int sample = 0; sample < 30; ++sample) {
    s.run(250);
    const auto c = cl.classify(s);
    ASSERT_EQ(c.cls.size(), drugs.size());
    EXPECT_EQ(c.n_residue + c.n_deposited + c.n_airborne, static_cast<int>(drugs.size()));
    std::size_t in_fragments = 0;
    for (const auto& f : c.fragments) in_fragments += f.size();
    EXPECT_EQ(in_fragments, static_cast<std::size_t>(c.n_airborne));
    // flood fill over all particle pairs (brute force)
    const auto& P = s.particles;
    const std::size_t n = drugs.size();
    std::vector<int> comp(n, -1);
    int nc = 0;
    // a drug embedded in the wall by the pinch rule is part of the wall
    auto emb = [&](std::size_t k) { return s.embedded(k + 1); };
    auto touch = [&](std::size_t a, std::size_t b) {
      return (P.x[a + 1] - P.x[b + 1]).norm() - 2e-6 <= 0.4e-9;
    };
    for (std::size_t a = 0; a < n; ++a) {
      if (comp[a] >= 0 || emb(a)) continue;
      std::vector<std::size_t> stack{a};
      comp[a] = nc;
      while (!stack.empty()) {
        const std::size_t k = stack.back();
        stack.pop_back();
        for (std::size_t b = 0; b < n; ++b)
          if (comp[b] < 0 && !emb(b) && touch(k, b)) {
            comp[b] = nc;
            stack.push_back(b);
          }
      }
      ++nc;
    }
    std::vector<int> carrier_comp(static_cast<std::size_t>(nc), 0),
        wall_comp(static_cast<std::size_t>(nc), 0);
    for (std::size_t k = 0; k < n; ++k) {
      if (emb(k)) continue;
      const auto cc = static_cast<std::size_t>(comp[k]);
      if ((P.x[k + 1] - P.x[0]).norm() - 11e-6 <= 0.4e-9) carrier_comp[cc] = 1;
      if (P.x[k + 1].z() - 1e-6 <= 0.4e-9) wall_comp[cc] = 1;
      for (std::size_t b = 0; b < n; ++b)
        if (emb(b) && touch(k, b)) wall_comp[cc] = 1;
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (emb(k)) {
        EXPECT_EQ(c.cls[k], dem::DrugClass::Deposited) << "embedded drug " << k;
        continue;
      }
      const auto cc = static_cast<std::size_t>(comp[k]);
      const auto expect = carrier_comp[cc]
                              ? dem::DrugClass::Residue
                              : (wall_comp[cc] ? dem::DrugClass::Deposited : dem::DrugClass::Airborne);
      EXPECT_EQ(c.cls[k], expect) << "sample " << sample << " drug " << k;
    }
  }
}

// A drug flickering around the link distance keeps its class with hysteresis and flips without it.
TEST(Classify, HysteresisStopsFlicker) {
  dem::System s;
  const int m = s.materials.add(dem::Material{});
  s.particles.add(Vec3::Zero(), 20e-6, 1500, m);
  s.particles.add(Vec3(0, 0, 11e-6 + 0.3e-9), 2e-6, 1500, m);
  s.set_effects({"hertz"});
  s.init(1e-9);
  dem::Classifier with(0, {1}, 0.4e-9, 1e-9), without(0, {1}, 0.4e-9, 0.0);
  int flips_with = 0, flips_without = 0;
  auto prev_with = with.classify(s).cls[0], prev_without = without.classify(s).cls[0];
  for (int k = 0; k < 10; ++k) {
    s.particles.x[1].z() = 11e-6 + (k % 2 ? 0.3e-9 : 0.9e-9);
    const auto a = with.classify(s).cls[0], b = without.classify(s).cls[0];
    flips_with += a != prev_with;
    flips_without += b != prev_without;
    prev_with = a;
    prev_without = b;
  }
  EXPECT_EQ(flips_with, 0);
  EXPECT_EQ(flips_without, 10);
}

}  // namespace
}  // namespace dpiflow::impact
