// The Ceres path: nonlinear models, robust losses, bounds.
#include <gtest/gtest.h>

#include <cmath>

#include "stages/surface/fit.hpp"

using namespace dpiflow::surface;

namespace {
FitData logistic_data(double a, double b, double c) {
  FitData d;
  for (double v : {1.0, 2.0, 3.0, 5.0, 7.0, 10.0, 15.0, 20.0})
    for (double t : {15.0, 45.0, 90.0}) {
      d.x.push_back({v, t});
      d.y.push_back(1 / (1 + std::exp(-(a + b * v + c * t))));
    }
  return d;
}
}  // namespace

TEST(SurfaceFitCeres, LogisticModelRecoversItsCoefficients) {
  auto d = logistic_data(-3, 0.4, 0.01);
  auto e = Expression::parse("inv_logit(a + b*v + c*theta)", {"v", "theta"});
  ASSERT_FALSE(e.linear());
  auto f = fit(e, d);
  EXPECT_EQ(f.solver, "ceres");
  EXPECT_NEAR(f.coef[0], -3, 1e-8);
  EXPECT_NEAR(f.coef[1], 0.4, 1e-9);
  EXPECT_NEAR(f.coef[2], 0.01, 1e-10);
  EXPECT_LT(f.rmse, 1e-12);
  EXPECT_FALSE(f.agree_fitted.has_value());  // nothing to cross-check against
  ASSERT_TRUE(f.cv_rmse.has_value());        // LOO by refits
  EXPECT_LT(*f.cv_rmse, 1e-9);
}

TEST(SurfaceFitCeres, NonlinearStandardErrorsMatchTheLinearisedFormula) {
  auto d = logistic_data(-3, 0.4, 0.01);
  for (std::size_t i = 0; i < d.y.size(); ++i) d.y[i] += 0.01 * std::sin(3.1 * double(i));
  auto e = Expression::parse("inv_logit(a + b*v + c*theta)", {"v", "theta"});
  auto f = fit(e, d);
  // sigma^2 (J^T J)^-1 with J = d f / d coef at the solution, computed here by hand.
  double JtJ[3][3] = {};
  for (std::size_t i = 0; i < d.y.size(); ++i) {
    double z = f.coef[0] + f.coef[1] * d.x[i][0] + f.coef[2] * d.x[i][1];
    double s = 1 / (1 + std::exp(-z)), g = s * (1 - s);
    double J[3] = {g, g * d.x[i][0], g * d.x[i][1]};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) JtJ[a][b] += J[a] * J[b];
  }
  // invert the 3x3 by cofactors
  auto& m = JtJ;
  double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
               m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  double inv00 = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) / det;
  double inv11 = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det;
  double inv22 = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det;
  double s2 = f.rss / double(f.n - f.p);
  EXPECT_NEAR(*f.std_error[0], std::sqrt(s2 * inv00), 1e-6 * std::sqrt(s2 * inv00));
  EXPECT_NEAR(*f.std_error[1], std::sqrt(s2 * inv11), 1e-6 * std::sqrt(s2 * inv11));
  EXPECT_NEAR(*f.std_error[2], std::sqrt(s2 * inv22), 1e-6 * std::sqrt(s2 * inv22));
}

TEST(SurfaceFitCeres, RobustLossResistsAnOutlierRun) {
  FitData d;
  for (int i = 0; i < 30; ++i) {
    double v = 1 + i;
    d.x.push_back({v});
    d.y.push_back(0.2 + 0.01 * v + 0.001 * std::sin(2.3 * i));
  }
  d.y[12] += 0.5;  // one failed run
  auto e = Expression::parse("a + b*v", {"v"});
  auto plain = fit(e, d);
  for (Loss l : {Loss::Huber, Loss::Cauchy}) {
    FitOptions o;
    o.loss = l;
    o.loss_scale = 0.005;
    auto r = fit(e, d, o);
    EXPECT_EQ(r.solver, "ceres");
    EXPECT_LT(std::fabs(r.coef[0] - 0.2), 0.2 * std::fabs(plain.coef[0] - 0.2));
    EXPECT_LT(std::fabs(r.coef[1] - 0.01), 0.2 * std::fabs(plain.coef[1] - 0.01));
  }
}

TEST(SurfaceFitCeres, BoundsAreHonoured) {
  FitData d;
  for (int i = 0; i < 20; ++i) d.x.push_back({double(i)}), d.y.push_back(-0.1 + 0.05 * i);
  auto e = Expression::parse("a + b*v", {"v"});
  FitOptions o;
  o.bounds["a"] = {0.0, 1.0};
  auto f = fit(e, d, o);
  EXPECT_EQ(f.coef[0], 0.0);  // the bound is active
  EXPECT_EQ(f.solver, "ceres+active-set");
  // With a = 0 the best slope is sum(v y)/sum(v^2).
  double svy = 0, svv = 0;
  for (int i = 0; i < 20; ++i) svy += i * d.y[i], svv += double(i) * i;
  EXPECT_NEAR(f.coef[1], svy / svv, 1e-10);
  o.bounds["zz"] = {0, 1};
  EXPECT_THROW(fit(e, d, o), FitError);
}

TEST(SurfaceFitCeres, RankDeficientNonlinearModelIsNamed) {
  auto d = logistic_data(-3, 0.4, 0.01);
  auto e = Expression::parse("inv_logit(a + b*v + c*v)", {"v", "theta"});
  try {
    fit(e, d);
    FAIL() << "expected a FitError";
  } catch (const FitError& err) {
    std::string m = err.what();
    EXPECT_NE(m.find("Jacobian at the solution is rank-deficient"), std::string::npos) << m;
  }
}
