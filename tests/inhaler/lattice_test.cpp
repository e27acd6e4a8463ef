// `lattice` import: a regular-grid CSV, any row order, masked, trilinear, rescaled by inlet velocity.
#include <algorithm>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stages/dem/flow/lattice.hpp"

using namespace dpiflow::dem;
using Eigen::Vector3d;

namespace {
Vector3d lin_u(const Vector3d& x) {
  return Vector3d(1 + 2 * x.x() - 3 * x.y() + 0.5 * x.z(), -2 + x.x() + 4 * x.z(), 3 - x.y() + 2 * x.z());
}
double lin_k(const Vector3d& x) {
  return 5 + x.x() + 2 * x.y() + 3 * x.z();
}
double lin_e(const Vector3d& x) {
  return 50 + 10 * x.x() - x.z();
}

// Lattice 0..nx-1 (spacing h) with a linear field; rows optionally shuffled, some points removed.
std::string make_csv(int n, double h, bool header, bool shuffle, bool turbulence,
                     const std::vector<Vector3d>& removed = {}) {
  std::vector<std::string> rows;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vector3d x(-0.5 + i * h, 0.25 + j * h, k * h);
        bool skip = false;
        for (const auto& r : removed) skip = skip || (r - x).norm() < 1e-12;
        if (skip) continue;
        const Vector3d u = lin_u(x);
        std::ostringstream s;
        s.precision(17);
        s << x.x() << "," << x.y() << "," << x.z() << "," << u.x() << "," << u.y() << "," << u.z();
        if (turbulence) s << "," << lin_k(x) << "," << lin_e(x);
        rows.push_back(s.str());
      }
  if (shuffle) std::shuffle(rows.begin(), rows.end(), std::mt19937(11));
  std::string out = header ? (turbulence ? "x,y,z,Ux,Uy,Uz,k,epsilon\n" : "x,y,z,Ux,Uy,Uz\n") : "";
  for (const auto& r : rows) out += r + "\n";
  return out;
}
}  // namespace

TEST(LatticeFlow, ReproducesALinearFieldExactly) {
  const double h = 0.125;
  const auto lf = LatticeFlow::from_csv_text(make_csv(5, h, true, false, true), "lin.csv", 40);
  EXPECT_EQ(lf.nx(), 5);
  EXPECT_EQ(lf.fluid_points(), 125u);
  EXPECT_TRUE(lf.has_turbulence());
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0, 4 * h);
  for (int i = 0; i < 500; ++i) {
    const Vector3d x(-0.5 + U(rng), 0.25 + U(rng), U(rng));
    const auto s = lf.at(x, 0);
    ASSERT_TRUE(s.fluid);
    EXPECT_LT((s.u - lin_u(x)).norm(), 1e-12);
    EXPECT_NEAR(s.k, lin_k(x), 1e-12);
    EXPECT_NEAR(s.epsilon, lin_e(x), 1e-11);
  }
  EXPECT_FALSE(lf.at(Vector3d(-0.6, 0.3, 0.1), 0).fluid);  // outside the lattice
}

TEST(LatticeFlow, RowOrderDoesNotMatter) {
  const auto a = LatticeFlow::from_csv_text(make_csv(4, 0.2, false, false, false), "a", 30);
  const auto b = LatticeFlow::from_csv_text(make_csv(4, 0.2, false, true, false), "b", 30);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(0, 0.6);
  for (int i = 0; i < 200; ++i) {
    const Vector3d x(-0.5 + U(rng), 0.25 + U(rng), U(rng));
    EXPECT_EQ(a.at(x, 0).u, b.at(x, 0).u);
  }
}

TEST(LatticeFlow, MissingPointsAreSolid) {
  const double h = 0.25;
  // remove all 8 corners of the cell [0,h]^3 around (-0.5+h/2, 0.25+h/2, h/2), plus one more node
  std::vector<Vector3d> gone;
  for (int c = 0; c < 8; ++c)
    gone.emplace_back(-0.5 + (c & 1) * h, 0.25 + ((c >> 1) & 1) * h, ((c >> 2) & 1) * h);
  const Vector3d single(-0.5 + 3 * h, 0.25 + 3 * h, 3 * h);
  gone.push_back(single);
  const auto lf = LatticeFlow::from_csv_text(make_csv(5, h, true, true, false, gone), "holes", 40);
  EXPECT_EQ(lf.fluid_points(), 125u - 9u);
  EXPECT_FALSE(lf.at(Vector3d(-0.5 + h / 2, 0.25 + h / 2, h / 2), 0).fluid);
  // next to the missing single node: interpolated from the fluid corners only (renormalised weights)
  const auto s = lf.at(single - Vector3d(0.1 * h, 0.1 * h, 0.1 * h), 0);
  EXPECT_TRUE(s.fluid);
  EXPECT_TRUE(s.u.allFinite());
  // a cell far from the holes is still exact
  const Vector3d far(-0.5 + 2.5 * h, 0.25 + 1.5 * h, 2.5 * h);
  EXPECT_LT((lf.at(far, 0).u - lin_u(far)).norm(), 1e-12);
}

TEST(LatticeFlow, RescalesWithTheInletVelocity) {
  auto lf = LatticeFlow::from_csv_text(make_csv(3, 0.5, true, false, true), "s", 40);
  const Vector3d x(-0.3, 0.6, 0.4);
  const auto a = lf.at(x, 0);
  lf.set_velocity(60);
  const auto b = lf.at(x, 0);
  EXPECT_LT((b.u - 1.5 * a.u).norm(), 1e-12);
  EXPECT_NEAR(b.k, 2.25 * a.k, 1e-12);
  EXPECT_NEAR(b.epsilon, 3.375 * a.epsilon, 1e-10);
  EXPECT_DOUBLE_EQ(lf.reference_velocity(), 60);
  EXPECT_DOUBLE_EQ(lf.lattice_reference_velocity(), 40);
}

TEST(LatticeFlow, HeaderColumnsMayComeInAnyOrder) {
  const std::string csv = "Uz,Uy,Ux,z,y,x\n0,0,1,0,0,0\n0,0,1,0,0,1\n0,0,3,0,1,0\n0,0,3,0,1,1\n";
  const auto lf = LatticeFlow::from_csv_text(csv, "order", 1);
  EXPECT_NEAR(lf.at(Vector3d(0.5, 0.5, 0), 0).u.x(), 2.0, 1e-12);
}

TEST(LatticeFlow, BadInputNamesFileAndLine) {
  auto msg = [](const std::string& text) {
    try {
      LatticeFlow::from_csv_text(text, "bad.csv", 40);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg("x,y,z,Ux,Uy,Uz\n0,0,0,1,1,1\n1,0,0,1,x,1\n").find("bad.csv:3:"), std::string::npos);
  EXPECT_NE(msg("0,0,0,1,1,1\n1,0,0,1,1\n").find("bad.csv:2: expected 6 columns"), std::string::npos);
  EXPECT_NE(msg("0,0,0,1,1,1\n1,0,0,1,1,1\n0,0,0,2,2,2\n").find("duplicate lattice point (first on line 1)"),
            std::string::npos);
  EXPECT_NE(msg("0,0,0,1,1,1\n1,0,0,1,1,1\n0.5,0,0,1,1,1\n0.75,0,0,1,1,1\n0.3,0,0,1,1,1\n")
                .find("not on the regular"),
            std::string::npos);
  EXPECT_NE(msg("a,b,c\n1,2,3\n").find("header lacks"), std::string::npos);
  EXPECT_NE(msg("").find("no data rows"), std::string::npos);
}
