// The fitter on linear models: exact-by-construction data, Ceres against the direct solve and an SVD,
// standard errors, cross-validation against brute force, weights, determinism, certified reference data.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>

#include "stages/surface/fit.hpp"

using namespace dpiflow::surface;

namespace {

// The paper's design for one carrier size: 4 velocities x 6 angles x 4 orientations.
FitData paper_grid(const std::vector<double>& c, double noise) {
  FitData d;
  int k = 0;
  for (double v : {5.0, 10.0, 15.0, 20.0})
    for (double th : {15.0, 30.0, 45.0, 60.0, 75.0, 90.0})
      for (int o = 0; o < 4; ++o, ++k) {
        double y = c[0] + c[1] * v + c[2] * th + c[3] * v * v + c[4] * th * th;
        y += noise * std::sin(1.7 * k + 0.3 * o);  // deterministic "noise"
        d.x.push_back({v, th});
        d.y.push_back(y);
      }
  return d;
}

const char* kEq5 = "a + b*v + c*theta + d*v^2 + e*theta^2";

}  // namespace

TEST(SurfaceFitLinear, RecoversExactCoefficientsOfEq5) {
  // Dyadic coefficients and integer grid points: every y is exact in double, so the answer is known exactly.
  std::vector<double> c = {0.125, 0.0234375, -0.001953125, -0.000244140625, 0.0000152587890625};
  auto d = paper_grid(c, 0);
  auto e = Expression::parse(kEq5, {"v", "theta"});
  auto f = fit(e, d);
  ASSERT_EQ(f.coef.size(), 5u);
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(f.coef[j], c[j], 1e-13 * std::fabs(c[j])) << f.coef_names[j];
  EXPECT_EQ(f.solver, "qr");
  EXPECT_LT(f.rmse, 1e-15);
  EXPECT_EQ(f.n, 96);
  EXPECT_EQ(f.domain.at("v"), (std::pair<double, double>{5, 20}));
  EXPECT_EQ(f.domain.at("theta"), (std::pair<double, double>{15, 90}));
  ASSERT_TRUE(f.agree_fitted.has_value());
  EXPECT_LT(*f.agree_fitted, 1e-10);
}

TEST(SurfaceFitLinear, CeresQrAndAnIndependentSvdAgree) {
  std::vector<double> c = {0.3, 0.02, -0.004, -0.0003, 0.00002};
  auto d = paper_grid(c, 0.01);
  auto e = Expression::parse(kEq5, {"v", "theta"});
  auto f = fit(e, d);
  // SVD of the raw design, columns scaled, in double.
  Eigen::MatrixXd X(d.y.size(), 5);
  Eigen::VectorXd y(d.y.size());
  for (std::size_t i = 0; i < d.y.size(); ++i) {
    double v = d.x[i][0], t = d.x[i][1];
    X.row(i) << 1, v, t, v * v, t * t;
    y(i) = d.y[i];
  }
  Eigen::VectorXd s = X.colwise().norm();
  Eigen::MatrixXd Xs = X * s.cwiseInverse().asDiagonal();
  Eigen::VectorXd b = Xs.bdcSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(y).cwiseQuotient(s);
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(f.coef[j], b(j), 1e-9 * std::fabs(b(j))) << f.coef_names[j];
  ASSERT_TRUE(f.agree_fitted && f.agree_coef && f.agree_std_error);
  EXPECT_LT(*f.agree_fitted, 1e-10);
  EXPECT_LT(*f.agree_coef, 1e-8);
  EXPECT_LT(*f.agree_std_error, 1e-6);  // linear formula vs ceres::Covariance
  EXPECT_NE(f.ceres_report.find("Ceres Solver Report"), std::string::npos);
}

TEST(SurfaceFitLinear, StandardErrorsMatchTheClosedForm) {
  // Straight line: se(b) = sigma / sqrt(sum (x - xbar)^2).
  FitData d;
  for (int i = 0; i < 10; ++i) {
    d.x.push_back({double(i)});
    d.y.push_back(2 + 0.5 * i + ((i % 3) - 1) * 0.1);
  }
  auto f = fit(Expression::parse("a + b*x", {"x"}), d);
  double rss = 0;
  for (double r : f.residual) rss += r * r;
  double sigma = std::sqrt(rss / 8), sxx = 82.5;
  EXPECT_NEAR(*f.std_error[1], sigma / std::sqrt(sxx), 1e-12);
  EXPECT_NEAR(*f.std_error[0], sigma * std::sqrt(1.0 / 10 + 4.5 * 4.5 / sxx), 1e-12);
  // R^2 against its definition.
  double ym = 0, tss = 0;
  for (double y : d.y) ym += y / 10;
  for (double y : d.y) tss += (y - ym) * (y - ym);
  EXPECT_NEAR(f.r2, 1 - rss / tss, 1e-13);
  EXPECT_NEAR(*f.adj_r2, 1 - (rss / 8) / (tss / 9), 1e-13);
}

TEST(SurfaceFitLinear, LeaveOneOutClosedFormEqualsBruteForce) {
  std::vector<double> c = {0.3, 0.02, -0.004, -0.0003, 0.00002};
  auto d = paper_grid(c, 0.02);
  auto e = Expression::parse(kEq5, {"v", "theta"});
  auto f = fit(e, d);
  ASSERT_TRUE(f.cv_rmse);
  FitOptions none;
  none.cv = CvMethod::None;
  none.cross_check = false;
  double acc = 0;
  for (std::size_t i = 0; i < d.y.size(); ++i) {
    FitData s;
    for (std::size_t k = 0; k < d.y.size(); ++k)
      if (k != i) s.x.push_back(d.x[k]), s.y.push_back(d.y[k]);
    auto g = fit(e, s, none);
    double r = d.y[i] - e.eval<double>(d.x[i].data(), g.coef.data());
    acc += r * r;
  }
  EXPECT_NEAR(*f.cv_rmse, std::sqrt(acc / d.y.size()), 1e-12);
  EXPECT_GT(*f.cv_rmse, f.rmse);  // prediction error exceeds the fit error

  FitOptions kf;
  kf.cv = CvMethod::KFold;
  kf.folds = 4;
  auto g = fit(e, d, kf);
  EXPECT_EQ(g.cv_method, "kfold4");
  ASSERT_TRUE(g.cv_rmse);
  EXPECT_GT(*g.cv_rmse, f.rmse);
}

TEST(SurfaceFitLinear, WeightTwoEqualsADuplicatedPoint) {
  std::vector<double> c = {0.3, 0.02, -0.004, -0.0003, 0.00002};
  auto d = paper_grid(c, 0.02);
  FitData w = d, dup = d;
  w.w.assign(d.y.size(), 1.0);
  w.w[7] = 2;
  dup.x.push_back(d.x[7]);
  dup.y.push_back(d.y[7]);
  auto e = Expression::parse(kEq5, {"v", "theta"});
  auto a = fit(e, w), b = fit(e, dup);
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(a.coef[j], b.coef[j], 1e-12 * std::fabs(b.coef[j]));
}

TEST(SurfaceFitLinear, FittingTwiceIsBitIdentical) {
  std::vector<double> c = {0.3, 0.02, -0.004, -0.0003, 0.00002};
  auto d = paper_grid(c, 0.02);
  auto e = Expression::parse(kEq5, {"v", "theta"});
  auto a = fit(e, d), b = fit(e, d);
  ASSERT_EQ(a.coef.size(), b.coef.size());
  EXPECT_EQ(std::memcmp(a.coef.data(), b.coef.data(), a.coef.size() * sizeof(double)), 0);
  EXPECT_EQ(a.to_json().dump(), b.to_json().dump());
  FitOptions robust;
  robust.loss = Loss::Huber;
  auto r1 = fit(e, d, robust), r2 = fit(e, d, robust);
  EXPECT_EQ(std::memcmp(r1.coef.data(), r2.coef.data(), r1.coef.size() * sizeof(double)), 0);
}

// NIST StRD Longley (higher difficulty): data and certified values from the NIST Statistical Reference
// Datasets.
TEST(SurfaceFitLinear, NistLongleyCertifiedValues) {
  const double y[] = {60323, 61122, 60171, 61187, 63221, 63639, 64989, 63761,
                      66019, 67857, 68169, 66513, 68655, 69564, 69331, 70551};
  const double x[16][6] = {
      {83.0, 234289, 2356, 1590, 107608, 1947},  {88.5, 259426, 2325, 1456, 108632, 1948},
      {88.2, 258054, 3682, 1616, 109773, 1949},  {89.5, 284599, 3351, 1650, 110929, 1950},
      {96.2, 328975, 2099, 3099, 112075, 1951},  {98.1, 346999, 1932, 3594, 113270, 1952},
      {99.0, 365385, 1870, 3547, 115094, 1953},  {100.0, 363112, 3578, 3350, 116219, 1954},
      {101.2, 397469, 2904, 3048, 117388, 1955}, {104.6, 419180, 2822, 2857, 118734, 1956},
      {108.4, 442769, 2936, 2798, 120445, 1957}, {110.8, 444546, 4681, 2637, 121950, 1958},
      {112.6, 482704, 3813, 2552, 123366, 1959}, {114.2, 502601, 3931, 2514, 125368, 1960},
      {115.7, 518173, 4806, 2572, 127852, 1961}, {116.9, 554894, 4007, 2827, 130081, 1962}};
  FitData d;
  for (int i = 0; i < 16; ++i) {
    d.x.push_back(std::vector<double>(x[i], x[i] + 6));
    d.y.push_back(y[i]);
  }
  auto e = Expression::parse("b0 + b1*x1 + b2*x2 + b3*x3 + b4*x4 + b5*x5 + b6*x6",
                             {"x1", "x2", "x3", "x4", "x5", "x6"});
  auto f = fit(e, d);
  const double cert[] = {-3482258.63459582, 15.0618722713733,       -0.358191792925910e-01, -2.02022980381683,
                         -1.03322686717359, -0.511041056535807e-01, 1829.15146461355};
  const double cert_se[] = {890420.383607373,  84.9149257747669,  0.334910077722432e-01, 0.488399681651699,
                            0.214274163161675, 0.226073200069370, 455.478499142212};
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(f.coef[j], cert[j], 1e-9 * std::fabs(cert[j])) << f.coef_names[j];
    EXPECT_NEAR(*f.std_error[j], cert_se[j], 1e-8 * cert_se[j]) << f.coef_names[j];
  }
  EXPECT_NEAR(f.r2, 0.995479004577296, 1e-12);
  EXPECT_NEAR(std::sqrt(f.rss / 9), 304.854073561965, 1e-8);
}
