// Numerical stability: ill-conditioned designs against exact answers, rank deficiency, bad data.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "stages/surface/fit.hpp"

using namespace dpiflow::surface;

namespace {

std::string fit_error(const std::string& model, const std::vector<std::string>& vars, const FitData& d) {
  try {
    fit(Expression::parse(model, vars), d);
  } catch (const FitError& e) {
    return e.what();
  }
  return "";
}

FitData grid(const std::vector<double>& vs, const std::vector<double>& ts) {
  FitData d;
  for (double v : vs)
    for (double t : ts) d.x.push_back({v, t}), d.y.push_back(0.1 * v - 0.001 * t + 1e-4 * v * t);
  return d;
}

}  // namespace

// A degree-6 polynomial in the raw angle (theta^6 reaches 5.3e11) with v terms and a cross term. Dyadic
// coefficients on an integer grid make every y exact, so the exact coefficients are known. 7 digits required.
TEST(SurfaceFitStability, HighDegreePolynomialOnRawVariables) {
  const char* model =
      "a + b*v + c*theta + d*v^2 + e*v*theta + f*theta^2 + g*theta^3 + h*theta^4 + i*theta^5 + j*theta^6";
  // Dyadic coefficients: each term is a multiple of 2^-37 below 2^5, so every y is exact in double.
  const double c[] = {0.75,
                      -std::ldexp(1, -4),
                      std::ldexp(1, -5),
                      std::ldexp(1, -9),
                      -std::ldexp(1, -11),
                      -std::ldexp(3, -12),
                      std::ldexp(1, -16),
                      -std::ldexp(1, -22),
                      std::ldexp(1, -29),
                      -std::ldexp(1, -37)};
  FitData d;
  for (int v = 1; v <= 20; v += 1)
    for (int t = 10; t <= 90; t += 5) {
      long double y = 0, vv = v, tt = t;
      const long double term[] = {1,
                                  vv,
                                  tt,
                                  vv * vv,
                                  vv * tt,
                                  tt * tt,
                                  tt * tt * tt,
                                  tt * tt * tt * tt,
                                  tt * tt * tt * tt * tt,
                                  tt * tt * tt * tt * tt * tt};
      for (int k = 0; k < 10; ++k) y += c[k] * term[k];
      ASSERT_EQ(y, static_cast<long double>(double(y)));  // the data are exact
      d.x.push_back({double(v), double(t)});
      d.y.push_back(double(y));
    }
  auto f = fit(Expression::parse(model, {"v", "theta"}), d);
  for (int k = 0; k < 10; ++k) EXPECT_NEAR(f.coef[k], c[k], 1e-7 * std::fabs(c[k])) << f.coef_names[k];
  EXPECT_GT(f.cond, 10);  // centred and scaled: far below the raw design's ~1e11
  ASSERT_TRUE(f.agree_fitted);
  EXPECT_LT(*f.agree_fitted, 1e-8);
}

// Two nearly collinear regressors (x2 = x1 + small dyadic wiggle): the exact coefficients must still come
// out.
TEST(SurfaceFitStability, NearlyCollinearSamples) {
  FitData d;
  const double a = 1.5, b = 2.25, c = -1.125;
  for (int i = 0; i < 40; ++i) {
    double x1 = 10 + i;
    double x2 = x1 + ((i * 7) % 5 - 2) * 0x1p-12;  // differs from x1 by at most 5e-4
    d.x.push_back({x1, x2});
    d.y.push_back(a + b * x1 + c * x2);  // exact: all values are multiples of 2^-15 below 2^8
  }
  auto f = fit(Expression::parse("a + b*x1 + c*x2", {"x1", "x2"}), d);
  EXPECT_NEAR(f.coef[0], a, 1e-7 * a);
  EXPECT_NEAR(f.coef[1], b, 1e-7 * b);
  EXPECT_NEAR(f.coef[2], c, 1e-7 * std::fabs(c));
  EXPECT_GT(f.cond, 1e3);
}

TEST(SurfaceFitStability, VariableThatNeverVariesNamesTheCoefficients) {
  auto d = grid({5, 10, 15, 20, 5, 10, 15, 20}, {45});
  auto msg = fit_error("a + b*v + c*theta + d*v^2 + e*theta^2", {"v", "theta"}, d);
  EXPECT_NE(msg.find("rank-deficient"), std::string::npos) << msg;
  EXPECT_NE(msg.find("coefficient c"), std::string::npos) << msg;
  EXPECT_NE(msg.find("coefficient e"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Variable theta never varies in the data (always 45)"), std::string::npos) << msg;
}

TEST(SurfaceFitStability, FewerDistinctPointsThanCoefficients) {
  FitData d;
  for (int rep = 0; rep < 4; ++rep)
    for (auto [v, t] : {std::pair{5.0, 15.0}, {10.0, 45.0}, {20.0, 90.0}})
      d.x.push_back({v, t}), d.y.push_back(v + t);
  auto msg = fit_error("a + b*v + c*theta + d*v^2 + e*theta^2", {"v", "theta"}, d);
  EXPECT_NE(msg.find("only 3 distinct data points for 5 coefficients"), std::string::npos) << msg;
  EXPECT_NE(msg.find("rank 3 for 5"), std::string::npos) << msg;
}

TEST(SurfaceFitStability, DuplicateTermIsNamed) {
  auto d = grid({5, 10, 15, 20}, {15, 30, 60, 90});
  auto msg = fit_error("a + b*v + c*(2*v)", {"v", "theta"}, d);
  EXPECT_NE(msg.find("cannot be determined apart from"), std::string::npos) << msg;
  EXPECT_TRUE(msg.find("coefficient c") != std::string::npos ||
              msg.find("coefficient b") != std::string::npos)
      << msg;
}

TEST(SurfaceFitStability, TooFewPointsAndEmptyData) {
  FitData d;
  EXPECT_NE(fit_error("a + b*v", {"v"}, d).find("no data points"), std::string::npos);
  d.x = {{1}};
  d.y = {2};
  EXPECT_NE(fit_error("a + b*v", {"v"}, d).find("fewer data points (1) than coefficients (2)"),
            std::string::npos);
}

TEST(SurfaceFitStability, NanAndInfAreRefusedWithThePoint) {
  auto d = grid({5, 10, 15, 20}, {15, 30, 60, 90});
  auto bad = d;
  bad.y[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(fit_error("a + b*v", {"v", "theta"}, bad).find("point 6: response is nan"), std::string::npos);
  bad = d;
  bad.point_labels.assign(d.y.size(), "");
  bad.point_labels[2] = "line 4";
  bad.x[2][1] = std::numeric_limits<double>::infinity();
  auto msg = fit_error("a + b*theta", {"v", "theta"}, bad);
  EXPECT_NE(msg.find("line 4: variable theta is inf"), std::string::npos) << msg;
  // An unused variable may be anything.
  EXPECT_EQ(fit_error("a + b*v", {"v", "theta"}, bad), "");
  bad = d;
  bad.w.assign(d.y.size(), 1.0);
  bad.w[0] = 0;
  EXPECT_NE(fit_error("a + b*v", {"v", "theta"}, bad).find("weights must be finite and > 0"),
            std::string::npos);
}

// Documented behaviour: a constant response fits exactly (intercept = the constant, the rest 0), R^2 = 1,
// constant_response = true.
TEST(SurfaceFitStability, ConstantResponse) {
  auto d = grid({5, 10, 15, 20}, {15, 30, 60, 90});
  for (auto& y : d.y) y = 0.25;
  auto f = fit(Expression::parse("a + b*v + c*theta + d*v^2 + e*theta^2", {"v", "theta"}), d);
  EXPECT_TRUE(f.constant_response);
  EXPECT_NEAR(f.coef[0], 0.25, 1e-15);
  for (int j = 1; j < 5; ++j) EXPECT_NEAR(f.coef[j], 0, 1e-15);
  EXPECT_EQ(f.r2, 1.0);
  for (auto& y : d.y) y = 0;  // e.g. no wall deposition at all
  auto g = fit(Expression::parse("a + b*v + c*theta + d*v^2 + e*theta^2", {"v", "theta"}), d);
  for (double c : g.coef) EXPECT_EQ(c, 0.0);
}

// Documented behaviour: n == p interpolates: no standard errors, no adjusted R^2, no LOO, and a warning.
TEST(SurfaceFitStability, AsManyPointsAsCoefficients) {
  FitData d;
  d.x = {{1}, {2}, {4}};
  d.y = {1, 4, 16};
  auto f = fit(Expression::parse("a + b*x + c*x^2", {"x"}), d);
  EXPECT_NEAR(f.coef[2], 1, 1e-14);
  EXPECT_FALSE(f.std_error[0].has_value());
  EXPECT_FALSE(f.adj_r2.has_value());
  EXPECT_FALSE(f.cv_rmse.has_value());
  EXPECT_FALSE(f.warnings.empty());
}
