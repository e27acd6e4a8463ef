// Van der Waals: force values of the spec's table, resting overlap of an adhered drug, and energy
// conservation of an undamped approach (docs/physics-stage1.md section 2 and 6 (a)-(c)).
#include <cmath>

#include <gtest/gtest.h>

#include "stages/dem/effects/vdw.hpp"
#include "stages/dem/timestep.hpp"
#include "tests/dem/scene_helpers.hpp"

namespace dpiflow::dem {
namespace {
using testing::material;

struct VdwRow {
  double h, r1, r2, f;  // r2 = 0: plane
};

TEST(Vdw, ForceTable) {
  const double h_dc = std::sqrt(1.59e-19 * 1.2e-19), h_dd = 1.2e-19, h_dw = std::sqrt(1.2e-19 * 6e-20),
               h_cw = std::sqrt(1.59e-19 * 6e-20);
  EXPECT_NEAR(h_dc, 1.381e-19, 0.001e-19);
  EXPECT_NEAR(h_dw, 8.485e-20, 0.001e-20);
  EXPECT_NEAR(h_cw, 9.767e-20, 0.001e-20);
  struct Case {
    double hamaker, h, r1, r2, f, tol;
  };
  const Case cases[] = {
      {h_dc, 0.4e-9, 1e-6, 50e-6, 1.410e-7, 0.001e-7}, {h_dc, 1e-9, 1e-6, 50e-6, 2.255e-8, 0.001e-8},
      {h_dc, 10e-9, 1e-6, 50e-6, 2.23e-10, 0.01e-10},  {h_dd, 0.4e-9, 1e-6, 1e-6, 6.245e-8, 0.001e-8},
      {h_dd, 1e-9, 1e-6, 1e-6, 9.98e-9, 0.01e-9},      {h_dd, 10e-9, 1e-6, 1e-6, 9.8e-11, 0.1e-11},
      {h_dw, 0.4e-9, 1e-6, 0, 8.835e-8, 0.001e-8},     {h_dw, 1e-9, 1e-6, 0, 1.413e-8, 0.001e-8},
      {h_dw, 10e-9, 1e-6, 0, 1.40e-10, 0.01e-10},      {h_cw, 0.4e-9, 50e-6, 0, 5.087e-6, 0.001e-6},
      {h_cw, 1e-9, 50e-6, 0, 8.14e-7, 0.01e-7},        {h_cw, 10e-9, 50e-6, 0, 8.14e-9, 0.01e-9},
  };
  for (const auto& c : cases) {
    const double f = c.r2 > 0 ? effects::vdw_sphere_sphere(c.hamaker, c.r1, c.r2, c.h)
                              : effects::vdw_sphere_plane(c.hamaker, c.r1, c.h);
    EXPECT_NEAR(f, c.f, c.tol) << "h = " << c.h << " r1 = " << c.r1 << " r2 = " << c.r2;
  }
  // the plane is the limit of a large sphere; the small-gap form H R* / (6 h^2)
  EXPECT_NEAR(
      effects::vdw_sphere_sphere(1e-19, 1e-6, 1.0, 1e-9) / effects::vdw_sphere_plane(1e-19, 1e-6, 1e-9), 1.0,
      1e-5);
  EXPECT_NEAR(effects::vdw_sphere_sphere(1e-19, 1e-6, 1e-6, 1e-12) / (1e-19 * 0.5e-6 / (6e-24)), 1.0, 1e-4);
}

// A 2 um drug on a fixed 100 um carrier (handled apart as a large body) settles where Hertz balances
// F_vdw(h_min): 15.6 nm with E = 1e8 Pa (spec table), checked against the balance solved here to 1%.
TEST(Vdw, RestingOverlapOfAdheredDrug) {
  System s;
  const int carrier = s.materials.add(material(1e8, 0.3, 1590, 0.3, 0.5, 0.5, 1.59e-19));
  const int drug = s.materials.add(material(1e8, 0.3, 1490, 0.3, 0.5, 0.5, 1.2e-19));
  s.particles.add(Vec3::Zero(), 100e-6, 1590, carrier, Vec3::Zero(), Vec3::Zero(), true);
  s.particles.add(Vec3(0, 0, 51e-6 + 0.4e-9), 2e-6, 1490, drug);
  s.set_effects({"hertz", "damping", "vdw"});
  const auto ts = choose_time_step(s, 0.5);
  s.init(ts.dt);
  s.run(static_cast<long>(20e-6 / ts.dt));
  const double overlap = 51e-6 - s.particles.x[1].z();
  // closed-form balance: (4/3) E* sqrt(R*) d^(3/2) = F_vdw(h_min)
  const auto& p = s.materials.pair(carrier, drug);
  const double rs = 1e-6 * 50e-6 / 51e-6;
  const double f = effects::vdw_sphere_sphere(p.hamaker, 1e-6, 50e-6, 0.4e-9);
  const double d_ref = std::pow(f / (4.0 / 3.0 * p.e_star * std::sqrt(rs)), 2.0 / 3.0);
  EXPECT_NEAR(d_ref, 15.6e-9, 0.1e-9);  // the spec's value
  EXPECT_NEAR(overlap, d_ref, 0.01 * d_ref);
  EXPECT_LT(s.particles.v[1].norm(), 1e-4);
}

// Undamped approach from rest at 50 nm under vdW only: kinetic energy at h_min = work of the force from 50 nm
// to h_min (integrated here by Simpson's rule, independently of the potential), to 0.1%.
TEST(Vdw, EnergyConservedOnUndampedApproach) {
  System s;
  const int carrier = s.materials.add(material(1e8, 0.3, 1590, 0.3, 0, 0, 1.59e-19));
  const int drug = s.materials.add(material(1e8, 0.3, 1490, 0.3, 0, 0, 1.2e-19));
  s.particles.add(Vec3::Zero(), 100e-6, 1590, carrier, Vec3::Zero(), Vec3::Zero(), true);
  const double h0 = 50e-9, hmin = 0.4e-9;
  s.particles.add(Vec3(0, 0, 51e-6 + h0), 2e-6, 1490, drug);
  s.set_effects({"vdw"});
  s.options.h_min = hmin;
  s.init(0.1e-9);
  const double hamaker = s.materials.pair(carrier, drug).hamaker;
  s.run(2000000, [&](const System& sys) { return sys.particles.x[1].z() - 51e-6 > hmin; });
  const double gap = s.particles.x[1].z() - 51e-6;
  ASSERT_LE(gap, hmin);
  // below h_min the force is constant F(h_min)
  const double ke = 0.5 * s.particles.mass[1] * s.particles.v[1].squaredNorm() -
                    effects::vdw_sphere_sphere(hamaker, 1e-6, 50e-6, hmin) * (hmin - gap);
  // Simpson on a log grid
  const int n = 20000;
  const double a = std::log(hmin), b = std::log(h0), dh = (b - a) / n;
  double work = 0;
  for (int k = 0; k <= n; ++k) {
    const double h = std::exp(a + k * dh);
    const double wgt = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
    work += wgt * effects::vdw_sphere_sphere(hamaker, 1e-6, 50e-6, h) * h;
  }
  work *= dh / 3;
  EXPECT_NEAR(ke, work, 1e-3 * work);
  // and the system's own energy bookkeeping agrees (the guard relies on it)
  EXPECT_NEAR(s.total_energy(),
              (effects::vdw_potential_sphere_sphere(hamaker, 1e-6, 50e-6, h0) -
               effects::vdw_potential_sphere_sphere(hamaker, 1e-6, 50e-6, 100e-9)),
              2e-3 * work);
}

}  // namespace
}  // namespace dpiflow::dem
