// Stage II dynamics: no tunnelling at 100 m/s, impulse and soft impacts against closed forms, enduring
// contacts, carrier-carrier impulses, drag relaxation, and determinism.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "stages/dem/flow/flow_field.hpp"
#include "stages/inhaler/carrier_forces.hpp"
#include "stages/inhaler/carrier_tracker.hpp"
#include "stages/inhaler/inhaler_stage.hpp"

using namespace dpiflow;
using namespace dpiflow::inhaler;
using Eigen::Vector3d;

namespace {
class UniformFlow : public dem::FlowField {
 public:
  explicit UniformFlow(Vector3d u = Vector3d::Zero()) : u_(u) {}
  dem::FlowSample at(const Vector3d&, double) const override {
    dem::FlowSample s;
    s.u = u_;
    return s;
  }

 private:
  Vector3d u_;
};

InhalerConfig ballistic() {
  InhalerConfig c;
  c.drag = c.gravity = c.turbulent_dispersion = false;
  c.carrier_carrier = false;
  c.restitution = 1.0;
  c.friction = 0.0;
  c.rolling_friction = 0.0;
  c.end_time = 1e-3;
  return c;
}
const double kD = 100e-6;
}  // namespace

TEST(InhalerDynamics, NoTunnellingAt100MetresPerSecond) {
  const auto cfg = ballistic();
  UniformFlow still;
  CarrierTracker tr(cfg, still);
  struct Shot {
    Vector3d x, dir;
  };
  std::vector<Shot> shots = {
      {{8.5e-3, 0, 4e-3}, {1, 0, 0}},          // side wall
      {{8.5e-3, 0, 0.5e-3}, {0.2, 0.3, -1}},   // chamber base
      {{7e-3, 0, 7.5e-3}, {0, 0.2, 1}},        // chamber top
      {{0, 0, 7.5e-3}, {0, 0, -1}},            // capsule (its middle is always on the axis)
      {{0.7e-3, 0.7e-3, 7.5e-3}, {0, 0, 1}},   // grid face from below
      {{0.7e-3, 0.7e-3, 9.5e-3}, {0, 0, -1}},  // grid face from above
      {{0.1e-3, 0, 9.5e-3}, {0.35, 0, -1}},    // grid hole wall, oblique
      {{0, 0, 20e-3}, {1, 0.5, 0.1}},          // barrel
      {{8.7e-3, 0, 7.7e-3}, {1, 0, 1}},        // corner side wall / top
      {{4.4e-3, 0, 7.8e-3}, {1, 0, 1}},        // edge of the bore opening
  };
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-1, 1);
  while (shots.size() < 60) {  // random shots from random fluid points
    Vector3d x(9e-3 * U(rng), 9e-3 * U(rng), 19e-3 + 19e-3 * U(rng));
    if (tr.device().min_gap(x, 0.5 * kD, 0) < 1e-5 || !tr.device().in_fluid(x, 0)) continue;
    shots.push_back({x, Vector3d(U(rng), U(rng), U(rng))});
  }
  for (const auto& s : shots) tr.add_carrier(s.x, 100.0 * s.dir.normalized(), kD, 0);
  for (int i = 0; i < static_cast<int>(shots.size()); ++i) tr.activate(i);
  double worst = 0;
  for (double t = 0; t < 1e-3; t += 10e-6)
    for (int i = 0; i < static_cast<int>(shots.size()); ++i) {
      tr.advance(i, t, t + 10e-6);
      const auto& c = tr.carriers()[i];
      ASSERT_NE(c.status, 3) << "carrier " << i << " left the device through a wall";
      if (c.status == 2) continue;  // left through the exit plane
      ASSERT_TRUE(tr.device().in_fluid(c.x, t + 10e-6)) << "carrier " << i << " at t " << t;
      worst = std::min(worst, tr.device().min_gap(c.x, c.r, t + 10e-6));
    }
  EXPECT_GT(worst, -1e-9) << "deepest overlap";
  int hits[dem::kRegionCount] = {};
  for (const auto& e : tr.log().impacts) hits[e.region]++;
  for (int r : {dem::kSideWall, dem::kChamberBase, dem::kChamberTop, dem::kCapsule, dem::kGridFace,
                dem::kGridHole, dem::kBarrel})
    EXPECT_GT(hits[r], 0) << "no impact on " << dem::aerolizer_region_names()[r];
  // elastic, frictionless, no drag: the speed is kept through every bounce (the capsule adds its own)
  for (int i = 0; i < static_cast<int>(shots.size()); ++i) EXPECT_GT(tr.carriers()[i].v.norm(), 90.0);
}

TEST(InhalerDynamics, NormalImpactFollowsRestitution) {
  auto cfg = ballistic();
  cfg.restitution = 0.5;
  UniformFlow still;
  CarrierTracker tr(cfg, still);
  tr.add_carrier(Vector3d(0, 8.5e-3, 1e-3), Vector3d(0, 0, -10), kD, 0);  // 90 deg from the slots
  tr.activate(0);
  tr.advance(0, 0, 2e-4);
  ASSERT_EQ(tr.log().impacts.size(), 1u);
  const auto& e = tr.log().impacts[0];
  EXPECT_NEAR(e.vn, 10, 1e-9);
  EXPECT_NEAR(e.vt, 0, 1e-9);
  EXPECT_NEAR(e.angle_deg, 90, 1e-6);
  const double m = 1590 * M_PI / 6 * kD * kD * kD;
  EXPECT_NEAR(e.energy, 0.5 * m * 100, 1e-9 * m);
  EXPECT_NEAR(e.z, 0.0, 1e-12);
  EXPECT_NEAR(e.t, (1e-3 - 50e-6) / 10, 1e-9);
  EXPECT_EQ(e.region, dem::kChamberBase);
  EXPECT_NEAR(tr.carriers()[0].v.z(), 5.0, 1e-9);
}

TEST(InhalerDynamics, ObliqueImpactSlidesOrSticks) {
  for (double mu : {0.1, 1.0}) {
    auto cfg = ballistic();
    cfg.restitution = 0.5;
    cfg.friction = mu;
    UniformFlow still;
    CarrierTracker tr(cfg, still);
    tr.add_carrier(Vector3d(0, 8.5e-3, 0.5e-3), Vector3d(10, 0, -10), kD, 0);
    tr.activate(0);
    tr.advance(0, 0, 1e-4);
    ASSERT_EQ(tr.log().impacts.size(), 1u);
    EXPECT_NEAR(tr.log().impacts[0].angle_deg, 45, 1e-6);
    const auto& c = tr.carriers()[0];
    if (mu < 0.2) {
      EXPECT_NEAR(c.v.x(), 10 - mu * 1.5 * 10, 1e-9);  // Coulomb sliding: dv_t = mu (1 + e) v_n
    } else {
      EXPECT_NEAR(c.v.x(), 10 * 5.0 / 7.0, 1e-9);  // sticking: v_t' = 5/7 v_t, then rolling
      const Vector3d slip = c.v - c.r * c.w.cross(Vector3d::UnitZ());
      EXPECT_NEAR(slip.x(), 0, 1e-9);
    }
    EXPECT_NEAR(c.v.z(), 5, 1e-9);
  }
}

// The Hertz-Mindlin damping formula is calibrated for linear springs; with Hertz it gives e = 0.55 for a
// target of 0.5 at 10 m/s (docs/inhaler.md), hence the 12 % tolerance.
TEST(InhalerDynamics, SoftContactGivesTheSameReboundWithinTwelvePercent) {
  auto cfg = ballistic();
  cfg.restitution = 0.5;
  cfg.collision_model = CollisionModel::Soft;
  UniformFlow still;
  CarrierTracker tr(cfg, still);
  tr.add_carrier(Vector3d(0, 8.5e-3, 1e-3), Vector3d(0, 0, -10), kD, 0);
  tr.activate(0);
  tr.advance(0, 0, 2e-4);
  ASSERT_EQ(tr.log().impacts.size(), 1u);
  EXPECT_NEAR(tr.log().impacts[0].vn, 10, 1e-9);
  EXPECT_NEAR(tr.carriers()[0].v.z() / 10, 0.5, 0.06);
  EXPECT_GT(tr.log().counters.contact_substeps, 20);
  EXPECT_GE(tr.carriers()[0].x.z(), 0.5 * kD - 1e-9);
}

TEST(InhalerDynamics, SlowApproachIsAnEnduringContactNotAnImpact) {
  auto cfg = ballistic();
  cfg.gravity = true;
  cfg.g = Vector3d(0, 0, -9.81);  // presses it onto the base
  cfg.restitution = 0.5;
  cfg.friction = 0.3;
  UniformFlow still;
  CarrierTracker tr(cfg, still);
  tr.add_carrier(Vector3d(3e-3, 0, 50e-6 + 1e-6), Vector3d(0, 1.0, -0.1), kD, 0);
  tr.activate(0);
  for (double t = 0; t < 5e-3; t += 1e-4) tr.advance(0, t, t + 1e-4);
  EXPECT_TRUE(tr.log().impacts.empty());
  ASSERT_EQ(tr.log().contacts.size(), 1u);
  const auto& rec = tr.log().contacts[0];
  EXPECT_EQ(rec.region, dem::kChamberBase);
  EXPECT_GT(rec.duration, 4e-3);
  EXPECT_GT(rec.slip, 0);
  EXPECT_GT(rec.dissipated, 0);
  EXPECT_NEAR(tr.carriers()[0].x.z(), 50e-6, 1e-9);  // resting on the base
}

TEST(InhalerDynamics, CarrierCarrierHeadOnImpulse) {
  auto cfg = ballistic();
  cfg.carrier_carrier = true;
  cfg.carrier_restitution = 0.5;
  cfg.sync_step = 1e-5;
  cfg.end_time = 3e-4;
  UniformFlow still;
  CarrierTracker tr(cfg, still);
  tr.add_carrier(Vector3d(6e-3, -0.5e-3, 0.6e-3), Vector3d(0, 5, 0), kD, 0);
  tr.add_carrier(Vector3d(6e-3, 0.5e-3, 0.6e-3), Vector3d(0, -5, 0), kD, 0);
  tr.run();
  ASSERT_EQ(tr.log().impacts.size(), 2u);
  for (const auto& e : tr.log().impacts) {
    EXPECT_TRUE(e.with_carrier);
    EXPECT_NEAR(e.vn, 10, 1e-6);
    EXPECT_NEAR(e.angle_deg, 90, 1e-3);
    const double m = 1590 * M_PI / 6 * kD * kD * kD;
    EXPECT_NEAR(e.energy, 0.25 * m * 100, 1e-6 * m);  // reduced mass m/2
    EXPECT_NEAR(e.t, 0.9e-3 / 10, 1e-8);
  }
  EXPECT_NEAR(tr.carriers()[0].v.y(), -2.5, 1e-9);
  EXPECT_NEAR(tr.carriers()[1].v.y(), 2.5, 1e-9);
  EXPECT_GT(tr.carriers()[1].x.y() - tr.carriers()[0].x.y(), kD);
}

TEST(InhalerDynamics, DragRelaxesAndGravityGivesTheTerminalVelocity) {
  auto cfg = ballistic();
  cfg.drag = true;
  UniformFlow still;
  const double d = 20e-6;
  CarrierTracker tr(cfg, still);
  tr.add_carrier(Vector3d(6e-3, 0, 0.6e-3), Vector3d(0, 0.01, 0), d, 0);
  tr.activate(0);
  const double tau = relaxation_time(DragLaw::SchillerNaumann, d, 1590, still.rho_f, still.mu_f, 0.005);
  tr.advance(0, 0, tau);
  EXPECT_NEAR(tr.carriers()[0].v.y() / (0.01 * std::exp(-1.0)), 1.0, 0.01);
  // gravity along -y, Stokes settling v = g tau (1 - rho_f / rho_p)
  auto cfg2 = cfg;
  cfg2.gravity = true;
  CarrierTracker tr2(cfg2, still);
  tr2.add_carrier(Vector3d(6e-3, 0, 0.6e-3), Vector3d::Zero(), d, 0);
  tr2.activate(0);
  for (int k = 0; k < 100; ++k) tr2.advance(0, k * tau / 10, (k + 1) * tau / 10);  // tau follows Re per step
  const double vt = -9.81 * (1 - still.rho_f / 1590);
  const double tau_s =
      relaxation_time(DragLaw::SchillerNaumann, d, 1590, still.rho_f, still.mu_f, std::abs(vt * tau));
  EXPECT_NEAR(tr2.carriers()[0].v.y() / (vt * tau_s), 1.0, 0.01);
}

TEST(InhalerDynamics, DragLawsAgreeWithTheirCorrelations) {
  EXPECT_NEAR(drag_factor(DragLaw::SchillerNaumann, 100), 1 + 0.15 * std::pow(100, 0.687), 1e-12);
  EXPECT_NEAR(drag_factor(DragLaw::SchillerNaumann, 2000), 0.44 * 2000 / 24, 1e-12);
  EXPECT_NEAR(drag_factor(DragLaw::DiFelice, 100), std::pow(0.63 + 0.48, 2) * 100 / 24, 1e-12);
  // both within 15% of each other at Re 1..100 (they part above: 27% at Re 500)
  for (double re : {1.0, 10.0, 100.0})
    EXPECT_NEAR(drag_factor(DragLaw::DiFelice, re) / drag_factor(DragLaw::SchillerNaumann, re), 1.0, 0.15)
        << re;
}

TEST(InhalerDynamics, RunsAreAPureFunctionOfTheSeed) {
  Json p = {{"carrier", {{"count", 6}}}, {"end_time", 0.05}, {"injection", {{"duration", 0.01}}}};
  const auto cfg = config_from_params(p);
  const auto a = run_inhaler(cfg), b = run_inhaler(cfg);
  ASSERT_EQ(a.impacts.size(), b.impacts.size());
  for (std::size_t i = 0; i < a.impacts.size(); ++i) {
    EXPECT_EQ(a.impacts[i].t, b.impacts[i].t);
    EXPECT_EQ(a.impacts[i].v, b.impacts[i].v);
  }
  p["seed"] = 2;
  const auto c = run_inhaler(config_from_params(p));
  EXPECT_TRUE(c.impacts.size() != a.impacts.size() || (c.impacts.size() && c.impacts[0].t != a.impacts[0].t));
}
