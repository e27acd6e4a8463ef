// The Ceres side of the fitter (internal to stages/surface): least squares on the model expression with
// automatic derivatives (ceres::Jet), in a scaled parametrisation coef = A * gamma.
#pragma once
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "stages/surface/fit.hpp"

namespace dpiflow::surface::detail {

struct CeresProblem {
  const Expression* expr = nullptr;
  const FitData* data = nullptr;
  std::vector<int> rows;  // points used (indices into data)
  std::vector<double> A;  // p x p, row-major: coef = A * gamma
  Loss loss = Loss::None;
  double loss_scale = 1;
  std::vector<std::pair<double, double>> gamma_bounds;  // per gamma, +-inf = none; empty = no bounds
  int max_iterations = 500;
};

struct CeresOutcome {
  std::vector<double> gamma;
  bool usable = false;
  bool converged = false;
  std::string report;                            // BriefReport
  std::string message;                           // Ceres' termination message
  std::optional<std::vector<double>> cov_gamma;  // (J^T J)^-1 in gamma, p x p row-major; nullopt if it failed
};

CeresOutcome ceres_solve(const CeresProblem& problem, std::vector<double> gamma0, bool covariance);

// d residual_i / d gamma_k at gamma for every row of the problem (n x p row-major), residual = sw*(y - f).
std::vector<double> ceres_jacobian(const CeresProblem& problem, const std::vector<double>& gamma);

// The column-scaled Jacobian at gamma has a reciprocal condition number above 1e-13.
bool well_conditioned(const CeresProblem& problem, const std::vector<double>& gamma);

inline constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace dpiflow::surface::detail
