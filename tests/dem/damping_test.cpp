// Restitution of the nonlinear viscous damping against the table of docs/physics-stage1.md section 2 ("free",
// unclipped): e depends on c_n only, not on the impact speed.
#include <gtest/gtest.h>

#include "stages/dem/timestep.hpp"
#include "tests/dem/scene_helpers.hpp"

namespace dpiflow::dem {
namespace {
using testing::add_floor;
using testing::material;

double restitution(double cn, double v) {
  System s;
  const int m = s.materials.add(material(1e8, 0.3, 1490, 0.3, cn));
  s.particles.add(Vec3(0, 0, 1e-6 + 1e-10), 2e-6, 1490, m, Vec3(0, 0, -v));
  add_floor(s, s.materials.add(material(1e8, 0.3, 1000, 0.3, cn)));
  s.set_effects({"hertz", "damping"});
  s.enable_contact_log(true);
  s.materials.finalize();
  const auto ref = hertz_impact(s.materials.pair(0, 1).e_star, 1e-6, s.particles.mass[0], v);
  s.init(ref.contact_time / 3000);
  testing::run_until_contacts(s, 1, 20000);
  EXPECT_EQ(s.contact_log().size(), 1u);
  return s.particles.v[0].z() / v;
}

struct Row {
  double cn, e;
};

TEST(Damping, RestitutionAgainstCnTable) {
  for (Row r : {Row{0.05, 0.861}, Row{0.1, 0.741}, Row{0.3, 0.394}, Row{0.5, 0.184}, Row{0.7, 0.061}}) {
    const double e = restitution(r.cn, 1.0);
    EXPECT_NEAR(e, r.e, 0.005) << "c_n = " << r.cn;
  }
}

TEST(Damping, RestitutionIndependentOfSpeed) {
  const double e1 = restitution(0.3, 0.2), e2 = restitution(0.3, 5.0);
  EXPECT_NEAR(e1, e2, 0.002);
}

}  // namespace
}  // namespace dpiflow::dem
