// The analytic `swirl` field: mass balance, divergence, vortex peak, grid straightening, linearity in V, and
// the comparison with the OpenFOAM line samples (tests/inhaler/data, docs/flow-fields.md for the tolerances).
#include <array>
#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stages/dem/flow/swirl.hpp"

using namespace dpiflow::dem;
using Eigen::Vector3d;

namespace {
const double V = 40.0;
AerolizerParams geo() {
  return AerolizerParams{};
}
SwirlFlow field(double v = V) {
  const auto g = geo();
  return SwirlFlow(g, SwirlParams{}, v, capsule_omega(flow_rate_from_inlet_velocity(g, v)));
}
double u_theta(const SwirlFlow& f, double rho, double th, double z) {
  const Vector3d x(rho * std::cos(th), rho * std::sin(th), z);
  const Vector3d u = f.at(x, 0).u;
  return -u.x() * std::sin(th) + u.y() * std::cos(th);
}
// Flux of u through the cylinder of radius rho, z in [0, Hc] (outward positive).
double cylinder_flux(const SwirlFlow& f, double rho) {
  const double Hc = geo().chamber_height;
  const int nt = 720, nz = 400;
  double sum = 0;
  for (int i = 0; i < nt; ++i)
    for (int k = 0; k < nz; ++k) {
      const double th = 2 * M_PI * (i + 0.5) / nt, z = Hc * (k + 0.5) / nz;
      const Vector3d u = f.at(Vector3d(rho * std::cos(th), rho * std::sin(th), z), 0).u;
      sum += (u.x() * std::cos(th) + u.y() * std::sin(th)) * rho * (2 * M_PI / nt) * (Hc / nz);
    }
  return sum;
}
// Flux through the disk rho < R at height z (upward positive).
double disk_flux(const SwirlFlow& f, double z, double R) {
  const int nr = 400, nt = 360;
  double sum = 0;
  for (int j = 0; j < nr; ++j)
    for (int i = 0; i < nt; ++i) {
      const double r = R * (j + 0.5) / nr, th = 2 * M_PI * (i + 0.5) / nt;
      sum += f.at(Vector3d(r * std::cos(th), r * std::sin(th), z), 0).u.z() * r * (R / nr) * (2 * M_PI / nt);
    }
  return sum;
}
std::vector<std::array<double, 4>> read_xy(const std::string& name) {
  std::ifstream in(std::string(DPIFLOW_SOURCE_DIR) + "/tests/inhaler/data/" + name);
  std::vector<std::array<double, 4>> rows;
  std::array<double, 4> r;
  while (in >> r[0] >> r[1] >> r[2] >> r[3]) rows.push_back(r);
  return rows;
}
}  // namespace

// Radial flux into the cylinder rho through the band z in [z0, z1] (inward positive).
double band_inflow(const SwirlFlow& f, double rho, double z0, double z1) {
  const int nt = 360, nz = 400;
  double sum = 0;
  for (int i = 0; i < nt; ++i)
    for (int k = 0; k < nz; ++k) {
      const double th = 2 * M_PI * (i + 0.5) / nt, z = z0 + (z1 - z0) * (k + 0.5) / nz;
      const Vector3d u = f.at(Vector3d(rho * std::cos(th), rho * std::sin(th), z), 0).u;
      sum -= (u.x() * std::cos(th) + u.y() * std::sin(th)) * rho * (2 * M_PI / nt) * ((z1 - z0) / nz);
    }
  return sum;
}

TEST(SwirlFlow, EndWallLayerCarriesItsShareOfTheThroughFlow) {
  // The closed circulation carries no net flux, so the net inflow through a band is the through-flow's:
  // (1 - f) dz / Hc uniformly plus f (1 - (1 + s) e^-s) from the end-wall layer, s = depth / end_wall_layer.
  auto p = SwirlParams{};
  p.wall_through_flow = 0;  // isolate the through-flow (the circulation's band flux is not zero)
  for (double fe : {0.0, 0.5, 1.0}) {
    p.end_wall_through_flow = fe;
    const SwirlFlow f(geo(), p, V, 0);
    const double Q = f.flow_rate(), Hc = geo().chamber_height, d = 1e-3, s = d / p.end_wall_layer;
    const double expect = (1 - fe) * d / Hc + fe * (1 - (1 + s) * std::exp(-s));
    EXPECT_NEAR(band_inflow(f, 8.7e-3, Hc - d, Hc) / Q, expect, 5e-3) << "f " << fe;
    EXPECT_NEAR(cylinder_flux(f, 8.7e-3) / -Q, 1.0, 5e-3) << "f " << fe;
  }
}

TEST(SwirlFlow, MassBalanceThroughEveryCrossSection) {
  const auto f = field();
  const double Q = f.flow_rate();
  EXPECT_NEAR(Q, 2 * geo().slot_area() * V, 1e-15);
  for (double rho : {8.3e-3, 8.7e-3}) EXPECT_NEAR(cylinder_flux(f, rho) / -Q, 1.0, 5e-3) << "rho " << rho;
  // the uniform share (1 - f) is fed along the height, the end-wall share f only under the top
  const double fe = f.params().end_wall_through_flow;
  EXPECT_NEAR(disk_flux(f, 0.5e-3, geo().chamber_radius) / Q, (1 - fe) * 0.5 / 8.0, 5e-3);
  for (double z : {9.5e-3, 15e-3, 37e-3})
    EXPECT_NEAR(disk_flux(f, z, geo().barrel_radius) / Q, 1.0, 5e-3) << z;
  // through the grid's holes
  const double R = geo().barrel_radius, h = 6e-6, zg = 8.5e-3;
  double grid = 0;
  for (double x = -R + h / 2; x < R; x += h)
    for (double y = -R + h / 2; y < R; y += h) {
      const auto s = f.at(Vector3d(x, y, zg), 0);
      if (s.fluid) grid += s.u.z() * h * h;
    }
  EXPECT_NEAR(grid / Q, 1.0, 0.01);
}

TEST(SwirlFlow, DivergenceIsZero) {
  const auto f = field();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0, 1);
  const double h = 1e-6;
  int tested = 0;
  double worst = 0;
  for (int n = 0; n < 4000 && tested < 600; ++n) {
    const bool barrel = n % 3 == 0;
    const double rho = barrel ? 4.4e-3 * U(rng) : 8.9e-3 * U(rng);
    const double th = 2 * M_PI * U(rng);
    const double z = barrel ? 9.2e-3 + 28e-3 * U(rng) : 0.05e-3 + 7.9e-3 * U(rng);
    if (std::abs(rho - 4.5e-3) < 2e-5 || std::abs(std::sin(th)) < 0.01)
      continue;  // kinks: bore radius, slots
    const Vector3d x(rho * std::cos(th), rho * std::sin(th), z);
    double div = 0, scale = 0;
    bool ok = true;
    for (int a = 0; a < 3; ++a) {
      Vector3d e = Vector3d::Zero();
      e[a] = h;
      const auto sp = f.at(x + e, 0), sm = f.at(x - e, 0);
      ok = ok && sp.fluid && sm.fluid;
      const double d = (sp.u[a] - sm.u[a]) / (2 * h);
      div += d;
      scale += std::abs(d);
    }
    if (!ok) continue;
    ++tested;
    worst = std::max(worst, std::abs(div) / (scale + V / 1e-3));
  }
  EXPECT_GT(tested, 500);
  EXPECT_LT(worst, 1e-5);
}

TEST(SwirlFlow, PeakTangentialVelocityIsAboutTwiceTheSlotVelocity) {
  const auto f = field();
  double peak = 0, at = 0;
  for (double rho = 0.05e-3; rho < 9e-3; rho += 0.05e-3) {
    const double ut = u_theta(f, rho, M_PI / 2, 4e-3);
    if (ut > peak) peak = ut, at = rho;
  }
  EXPECT_GT(peak / V, 1.8);
  EXPECT_LT(peak / V, 2.3);
  EXPECT_NEAR(at, 3.5e-3, 0.3e-3);  // [OF] 3.5 mm
  // near the wall at the inlets the jet keeps it at about V
  const double wall = u_theta(f, 8.5e-3, 0.3, 1e-3);
  EXPECT_GT(wall / V, 0.7);
  EXPECT_LT(wall / V, 2.5);  // 2.1 with the default jet (docs/flow-fields.md)
}

TEST(SwirlFlow, ResidualSwirlAfterTheStandardGridIsBelowTenPercent) {
  const auto f = field();
  double chamber = 0, after = 0;
  for (double rho = 0.05e-3; rho < 9e-3; rho += 0.05e-3)
    chamber = std::max(chamber, u_theta(f, rho, 1.0, 4e-3));
  for (double rho = 0.05e-3; rho < 4.5e-3; rho += 0.05e-3)
    after = std::max(after, std::abs(u_theta(f, rho, 1.0, geo().grid_top() + 0.2e-3)));
  EXPECT_LT(after / chamber, 0.10);
  EXPECT_GT(after, 0.0);
}

TEST(SwirlFlow, IsLinearInTheInletVelocity) {
  const auto f1 = field(30), f2 = field(60);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int i = 0; i < 200; ++i) {
    const Vector3d x(9e-3 * U(rng), 9e-3 * U(rng), 19e-3 + 19e-3 * U(rng));
    const auto a = f1.at(x, 0), b = f2.at(x, 0);
    if (!a.fluid) continue;
    // the capsule spins with Q, so its volume is masked at different angles: only compare time 0 outside it
    EXPECT_LT((b.u - 2 * a.u).norm(), 1e-9 * (1 + a.u.norm()));
    EXPECT_NEAR(b.k, 4 * a.k, 1e-9 * a.k);
    EXPECT_NEAR(b.epsilon, 8 * a.epsilon, 1e-9 * a.epsilon);
  }
  EXPECT_DOUBLE_EQ(f2.reference_velocity(), 60);
}

TEST(SwirlFlow, ComparesWithTheOpenFoamLineSamples) {
  const auto f = field();
  // mid-chamber tangential velocity, r = 1.5 .. 8.3 mm (the vortex outside the solid-body core)
  const auto mid = read_xy("of_v40_sst_chamberMid_U.xy");
  ASSERT_EQ(mid.size(), 40u);
  double dev = 0;
  int n = 0;
  for (const auto& r : mid) {
    if (r[0] < 1.5e-3 || r[0] > 8.3e-3) continue;
    // along +y: at t = 0 the capsule lies along x (the OpenFOAM case has no capsule)
    dev += std::abs(u_theta(f, r[0], M_PI / 2, 4e-3) - r[2]) / std::abs(r[2]);
    ++n;
  }
  dev /= n;
  RecordProperty("chamber_mid_mean_rel_dev", std::to_string(dev));
  EXPECT_LT(dev, 0.25) << "mean |u_theta - OF| / OF on chamberMid";
  // barrel exit: near-plug axial profile, r < 4 mm
  const auto out = read_xy("of_v40_sst_barrelOut_U.xy");
  double devz = 0;
  int m = 0;
  for (const auto& r : out) {
    if (r[0] > 4.0e-3) continue;
    devz += std::abs(f.at(Vector3d(r[0], 0, 36e-3), 0).u.z() - r[3]) / r[3];
    ++m;
  }
  devz /= m;
  RecordProperty("barrel_out_mean_rel_dev", std::to_string(devz));
  EXPECT_LT(devz, 0.15) << "mean |u_z - OF| / OF on barrelOut";
  std::printf("OpenFOAM comparison: chamberMid u_theta %.3f, barrelOut u_z %.3f (mean relative deviation)\n",
              dev, devz);
}
