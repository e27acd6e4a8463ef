#include "stages/surface/ceres_solve.hpp"

#include <cmath>
#include <memory>

#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <Eigen/Dense>

namespace dpiflow::surface::detail {
namespace {

constexpr int kStride = 4;

struct PointResidual {
  const Expression* expr;
  const double* x;
  double y, sw;
  const std::vector<double>* A;
  int p;

  template <class T>
  bool operator()(T const* const* params, T* r) const {
    const T* g = params[0];
    std::vector<T> coef(std::size_t(p), T(0));
    for (int j = 0; j < p; ++j)
      for (int k = 0; k < p; ++k) {
        double a = (*A)[std::size_t(j * p + k)];
        if (a != 0) coef[std::size_t(j)] += T(a) * g[k];
      }
    r[0] = T(sw) * (T(y) - expr->eval<T>(x, coef.data()));
    return true;
  }
};

}  // namespace

// ceres::Covariance logs an error on a near-singular Jacobian; check first and leave the message to the
// caller.
bool well_conditioned(const CeresProblem& pb, const std::vector<double>& gamma) {
  const int p = int(pb.expr->coefficients().size()), n = int(pb.rows.size());
  auto jac = ceres_jacobian(pb, gamma);
  Eigen::MatrixXd J =
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(jac.data(), n, p);
  for (int j = 0; j < p; ++j) {
    double s = J.col(j).norm();
    if (!(s > 0)) return false;
    J.col(j) /= s;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  const auto& sv = svd.singularValues();
  return sv(p - 1) > 1e-13 * sv(0);
}

CeresOutcome ceres_solve(const CeresProblem& pb, std::vector<double> gamma0, bool covariance) {
  const int p = int(pb.expr->coefficients().size());
  CeresOutcome out;
  out.gamma = std::move(gamma0);
  ceres::Problem::Options popt;
  ceres::Problem problem(popt);
  for (int i : pb.rows) {
    auto* f = new ceres::DynamicAutoDiffCostFunction<PointResidual, kStride>(
        new PointResidual{pb.expr, pb.data->x[std::size_t(i)].data(), pb.data->y[std::size_t(i)],
                          pb.data->w.empty() ? 1.0 : std::sqrt(pb.data->w[std::size_t(i)]), &pb.A, p});
    f->AddParameterBlock(p);
    f->SetNumResiduals(1);
    ceres::LossFunction* loss = nullptr;
    if (pb.loss == Loss::Huber) loss = new ceres::HuberLoss(pb.loss_scale);
    if (pb.loss == Loss::Cauchy) loss = new ceres::CauchyLoss(pb.loss_scale);
    problem.AddResidualBlock(f, loss, out.gamma.data());
  }
  if (!pb.gamma_bounds.empty())
    for (int k = 0; k < p; ++k) {
      auto [lo, hi] = pb.gamma_bounds[std::size_t(k)];
      if (std::isfinite(lo)) problem.SetParameterLowerBound(out.gamma.data(), k, lo);
      if (std::isfinite(hi)) problem.SetParameterUpperBound(out.gamma.data(), k, hi);
    }

  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.function_tolerance = 1e-16;
  opt.gradient_tolerance = 1e-16;
  opt.parameter_tolerance = 1e-16;
  opt.max_num_iterations = pb.max_iterations;
  opt.num_threads = 1;  // determinism
  opt.logging_type = ceres::SILENT;
  opt.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  out.usable = summary.IsSolutionUsable();
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.report = summary.BriefReport();
  out.message = summary.message;

  if (covariance && out.usable && well_conditioned(pb, out.gamma)) {
    ceres::Covariance::Options copt;
    copt.algorithm_type = ceres::DENSE_SVD;
    copt.min_reciprocal_condition_number = 1e-14;
    copt.num_threads = 1;
    ceres::Covariance cov(copt);
    std::vector<std::pair<const double*, const double*>> blocks = {{out.gamma.data(), out.gamma.data()}};
    if (cov.Compute(blocks, &problem)) {
      std::vector<double> c(std::size_t(p * p));
      if (cov.GetCovarianceBlock(out.gamma.data(), out.gamma.data(), c.data())) out.cov_gamma = std::move(c);
    }
  }
  return out;
}

std::vector<double> ceres_jacobian(const CeresProblem& pb, const std::vector<double>& gamma) {
  const int p = int(pb.expr->coefficients().size());
  std::vector<double> jac(pb.rows.size() * std::size_t(p));
  // One Jet pass per coefficient keeps this simple (p is small).
  for (int k = 0; k < p; ++k) {
    std::vector<ceres::Jet<double, 1>> g(static_cast<std::size_t>(p));
    for (int m = 0; m < p; ++m) g[std::size_t(m)] = ceres::Jet<double, 1>(gamma[std::size_t(m)]);
    g[std::size_t(k)].v[0] = 1;
    const ceres::Jet<double, 1>* params[1] = {g.data()};
    for (std::size_t r = 0; r < pb.rows.size(); ++r) {
      int i = pb.rows[r];
      PointResidual f{pb.expr,
                      pb.data->x[std::size_t(i)].data(),
                      pb.data->y[std::size_t(i)],
                      pb.data->w.empty() ? 1.0 : std::sqrt(pb.data->w[std::size_t(i)]),
                      &pb.A,
                      p};
      ceres::Jet<double, 1> res;
      f(params, &res);
      jac[r * std::size_t(p) + std::size_t(k)] = res.v[0];
    }
  }
  return jac;
}

}  // namespace dpiflow::surface::detail
