// Drag: the loop of Drag::apply, which evaluates uniform and linear-shear flows inline (no virtual
// FlowField::at), against Drag::force at FlowField::at's velocity, particle by particle; with and without the
// Cunningham correction, fixed particles untouched.
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "stages/dem/effects/drag.hpp"
#include "stages/dem/flow/simple_flows.hpp"

namespace dpiflow::dem {
namespace {

void expect_apply_matches_force(const std::shared_ptr<const FlowField>& flow, DragModel model,
                                bool cunningham) {
  Particles p;
  // sizes mixed (the per-size factors are recomputed when the diameter changes), heights across the shear
  // layer (below the wall, inside, above), one fixed particle
  const double d[] = {2e-6, 2e-6, 5e-6, 2e-6, 100e-6, 2e-6};
  const double z[] = {-1e-6, 10e-6, 30e-6, 45e-6, 80e-6, 20e-6};
  for (int k = 0; k < 6; ++k)
    p.add(Vec3(1e-6 * k, -2e-6, z[k]), d[k], 1500, 0, Vec3(3.0 - k, 0.5 * k, -1.0), Vec3::Zero(), k == 5);
  Drag drag(flow, model, cunningham, 0.068e-6);
  drag.apply(p, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 expected =
        p.fixed[i] ? Vec3::Zero() : drag.force(2 * p.radius[i], flow->at(p.x[i], 0.0).u, p.v[i]);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(p.f[i][c], expected[c], 1e-13 * expected.norm()) << "particle " << i << " component " << c;
  }
}

TEST(Drag, UniformFlowMatchesForce) {
  const auto flow = std::make_shared<UniformFlow>(Vec3(20, 0, 0));
  expect_apply_matches_force(flow, DragModel::DiFelice, false);
  expect_apply_matches_force(flow, DragModel::DiFelice, true);
  expect_apply_matches_force(flow, DragModel::SchillerNaumann, false);
}

TEST(Drag, LinearShearFlowMatchesForce) {
  const auto flow = std::make_shared<LinearShearFlow>(Vec3(20, 0, 0), Vec3::Zero(), Vec3::UnitZ(), 50e-6);
  expect_apply_matches_force(flow, DragModel::DiFelice, false);
  expect_apply_matches_force(flow, DragModel::DiFelice, true);
  expect_apply_matches_force(flow, DragModel::SchillerNaumann, true);
}

}  // namespace
}  // namespace dpiflow::dem
