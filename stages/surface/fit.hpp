// The response-surface fitter shared by the `surface` stage and `dpiflow fit`.
//
// Linear-in-coefficients models (no robust loss, no bounds): solved directly by column-pivoted Householder QR
// in long double on the centred and scaled design, then solved again by Ceres (automatic derivatives on the
// model expression) and the two cross-checked. Nonlinear models, robust losses and bounds: Ceres only, with
// tight tolerances. docs/surfaces.md describes the method and every diagnostic.
#pragma once
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/json.hpp"
#include "stages/surface/expression.hpp"

namespace dpiflow::surface {

// A fit that cannot be done (rank-deficient design, bad data, bad options); what() says why and what to
// change.
class FitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Loss { None, Huber, Cauchy };
enum class CvMethod { None, Loo, KFold };

struct FitOptions {
  Loss loss = Loss::None;
  double loss_scale = 0.01;  // residual size at which the robust loss starts to discount (response units)
  std::map<std::string, std::pair<double, double>> bounds;  // coefficient -> [lower, upper]
  std::map<std::string, double> start;                      // nonlinear start values (default 0)
  CvMethod cv = CvMethod::Loo;
  int folds = 5;            // k of k-fold
  bool cross_check = true;  // linear models: also solve with Ceres and compare
  int max_iterations = 500;
  // Ceres and QR must agree to this relative difference in the fitted values; beyond it the fit fails.
  double agreement_tolerance = 1e-7;
};

// The data: one row per point; x[i][k] is the value of expression variable k at point i.
struct FitData {
  std::vector<std::vector<double>> x;
  std::vector<double> y;
  std::vector<double> w;                  // empty = all 1
  std::vector<std::string> point_labels;  // optional, used in error messages ("line 12", "impact 3f2a..")
};

struct FitResult {
  std::string model;
  std::vector<std::string> variables;  // the model's variables (all, as given to the expression)
  std::vector<std::string> coef_names;
  std::vector<double> coef;                      // in the user's units
  std::vector<std::optional<double>> std_error;  // nullopt when not defined (n == p)
  bool linear = false;
  std::string solver;  // "qr" (linear, direct + Ceres check), "ceres"
  int n = 0, p = 0;
  double rss = 0, r2 = 0, rmse = 0;
  std::optional<double> adj_r2;
  std::optional<double> cv_rmse;
  std::string cv_method;  // "loo", "kfold5", "none"
  double cond = 0;        // 2-norm condition number of the centred and scaled design (Jacobian)
  bool constant_response = false;
  // Ceres against the direct solve (linear models with cross_check): max relative differences.
  std::optional<double> agree_coef, agree_fitted, agree_std_error;
  std::string ceres_report;  // Ceres BriefReport of the (main or check) solve
  std::vector<double> fitted, residual;
  std::map<std::string, std::pair<double, double>> domain;  // used variable -> [min, max]
  std::vector<std::string> warnings;

  // Everything above as a JSON document (the form stored in the surface result).
  Json to_json() const;
};

// Fit `expr` to `data`. Throws FitError.
FitResult fit(const Expression& expr, const FitData& data, const FitOptions& options = {});

}  // namespace dpiflow::surface
