// The stage I air flow (docs/impact.md, "Stage I air flow"): the seed's shear flow as a linear layer over the
// wall does not detach drug from a carrier whose impact is too slow to detach anything (the paper's
// assumption), while a uniform stream at the full 20 m/s slip rolls drug off the carrier (the artefact that
// made the default change). The smallest scene that shows both: the quickstart's sparse coating (200 drugs on
// 100 um) at 1 m/s, normal impact.
#include <gtest/gtest.h>

#include "stages/impact/explain.hpp"
#include "stages/impact/impact_model.hpp"
#include "tests/impact/impact_helpers.hpp"

namespace dpiflow::impact {
namespace {
using testing::expect_consistent;
using testing::run;

Json slow_sparse_impact() {
  return Json{{"carrier", {{"material", "lactose"}, {"diameter", 100e-6}}},
              {"drug", {{"material", "mannitol"}, {"diameter", 2e-6}}},
              {"stiffness", "reduced"},
              {"drug_count", 200},
              {"velocity", 1.0},
              {"angle", M_PI / 2},
              {"orientation", 0}};
}

TEST(ImpactFlow, DefaultIsTheSeedsShearFlowAsALinearLayer) {
  const ImpactConfig c = impact_config(slow_sparse_impact());
  EXPECT_EQ(c.flow, "linear_shear");
  EXPECT_DOUBLE_EQ(c.shear_velocity, 20.0);
  EXPECT_DOUBLE_EQ(c.shear_layer, 1e-3);
}

TEST(ImpactFlow, ShearLayerAloneDetachesNoDrugInASlowImpact) {
  const auto o = run(slow_sparse_impact());
  expect_consistent(o);
  EXPECT_EQ(o.af, 0.0) << "fragments " << o.fragments.size();
  EXPECT_EQ(o.end_reason, "stable");
}

TEST(ImpactFlow, UniformFullSlipRollsDrugOff) {
  Json p = slow_sparse_impact();
  p["flow"] = "uniform";
  const auto o = run(p);
  expect_consistent(o);
  // drag 9.7 nN on a 2 um drug against a rolling resistance of ~1.4 nN: a large share leaves (0.57 measured)
  EXPECT_GT(o.af, 0.2);
}

// `dpiflow explain` predicts the stripping from drag against the rolling resistance mu_r' R* F_vdw / r: the
// uniform 20 m/s stream exceeds it (9.7 nN against ~1.4 nN), the default layer (about 2 m/s at the carrier's
// top) does not.
TEST(ImpactFlow, ExplainFlagsFlowStrippingOnlyForTheUniformStream) {
  auto drag_line = [](const Json& p) {
    for (const auto& l : explain_impact_params(p))
      if (l.effect == "drag") return l;
    ADD_FAILURE() << "no drag line";
    return ExplainLine{};
  };
  Json uniform = slow_sparse_impact();
  uniform["flow"] = "uniform";
  const auto u = drag_line(uniform), d = drag_line(slow_sparse_impact());
  EXPECT_NE(u.flag.find("flow stripping"), std::string::npos) << u.numbers;
  EXPECT_EQ(d.flag, "") << d.numbers;
}

}  // namespace
}  // namespace dpiflow::impact
