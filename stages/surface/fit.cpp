#include "stages/surface/fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include <Eigen/Dense>

#include "stages/surface/ceres_solve.hpp"

namespace dpiflow::surface {
namespace {

using LD = long double;
using MatL = Eigen::Matrix<LD, Eigen::Dynamic, Eigen::Dynamic>;
using VecL = Eigen::Matrix<LD, Eigen::Dynamic, 1>;

// A scaled column whose pivot falls below this fraction of the largest is taken as dependent: beyond a
// condition number of 1e12 a long double solve keeps fewer than 7 significant digits.
constexpr LD kRankTol = 1e-12L;

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

std::string label(const FitData& d, std::size_t i) {
  if (i < d.point_labels.size() && !d.point_labels[i].empty()) return d.point_labels[i];
  return "point " + std::to_string(i + 1);
}

void validate(const Expression& e, const FitData& d, const FitOptions& o) {
  const std::size_t n = d.y.size(), nv = e.variables().size();
  if (n == 0) throw FitError("no data points to fit");
  if (d.x.size() != n)
    throw FitError("internal: x has " + std::to_string(d.x.size()) + " rows, y has " + std::to_string(n));
  if (!d.w.empty() && d.w.size() != n) throw FitError("internal: weights and data differ in length");
  auto used = e.variables_used();
  for (std::size_t i = 0; i < n; ++i) {
    if (d.x[i].size() != nv)
      throw FitError("internal: " + label(d, i) + " has the wrong number of variables");
    for (std::size_t k = 0; k < nv; ++k)
      if (used[k] && !std::isfinite(d.x[i][k]))
        throw FitError(label(d, i) + ": variable " + e.variables()[k] + " is " + fmt(d.x[i][k]) +
                       " (not a finite number)");
    if (!std::isfinite(d.y[i]))
      throw FitError(label(d, i) + ": response is " + fmt(d.y[i]) + " (not a finite number)");
    if (!d.w.empty() && (!std::isfinite(d.w[i]) || d.w[i] <= 0))
      throw FitError(label(d, i) + ": weight is " + fmt(d.w[i]) + " (weights must be finite and > 0)");
  }
  for (const auto& [name, b] : o.bounds) {
    const auto& c = e.coefficients();
    if (std::find(c.begin(), c.end(), name) == c.end())
      throw FitError("bounds given for '" + name + "', which is not a coefficient of the model '" + e.text() +
                     "'");
    if (!(b.first <= b.second)) throw FitError("bounds of '" + name + "': lower > upper");
  }
  for (const auto& [name, v] : o.start) {
    const auto& c = e.coefficients();
    if (std::find(c.begin(), c.end(), name) == c.end())
      throw FitError("start value given for '" + name + "', which is not a coefficient of the model");
    if (!std::isfinite(v)) throw FitError("start value of '" + name + "' is not finite");
  }
  if (o.loss != Loss::None && !(o.loss_scale > 0)) throw FitError("the robust loss scale must be > 0");
  if (o.cv == CvMethod::KFold && (o.folds < 2 || std::size_t(o.folds) > n))
    throw FitError("k-fold cross-validation needs 2 <= k <= n (k = " + std::to_string(o.folds) +
                   ", n = " + std::to_string(n) + ")");
}

// Which coefficients the data cannot determine: the columns a pivoted QR of the scaled design finds
// dependent.
void check_rank(const MatL& Z, const Expression& e, const FitData& d, const std::string& what) {
  const int p = int(Z.cols());
  Eigen::ColPivHouseholderQR<MatL> qr(Z);
  qr.setThreshold(kRankTol);
  const int r = int(qr.rank());
  if (r == p) return;
  const auto& names = e.coefficients();
  const auto perm = qr.colsPermutation().indices();
  MatL R = qr.matrixR().topLeftCorner(p, p).template triangularView<Eigen::Upper>();
  std::ostringstream os;
  os << "the " << what << " is rank-deficient (rank " << r << " for " << p << " coefficients): ";
  for (int k = r; k < p; ++k) {
    int col = perm(k);
    os << (k > r ? "; " : "") << "coefficient " << names[std::size_t(col)];
    if (e.linear()) os << " (term " << e.node_text(e.basis_nodes()[std::size_t(col)]) << ")";
    VecL comb = VecL::Zero(r);
    if (r > 0) comb = R.topLeftCorner(r, r).template triangularView<Eigen::Upper>().solve(R.col(k).head(r));
    std::vector<std::string> with;
    LD mx = r > 0 ? comb.cwiseAbs().maxCoeff() : 0;
    for (int m = 0; m < r; ++m)
      if (std::fabs(comb(m)) > 1e-8L * mx && mx > 0) with.push_back(names[std::size_t(perm(m))]);
    if (with.empty()) {
      os << " cannot be determined (its column is zero on the data)";
    } else {
      os << " cannot be determined apart from ";
      for (std::size_t m = 0; m < with.size(); ++m) os << (m ? ", " : "") << with[m];
    }
  }
  // Hints: variables that never vary, too few distinct points.
  auto used = e.variables_used();
  std::set<std::vector<double>> distinct;
  for (const auto& row : d.x) {
    std::vector<double> key;
    for (std::size_t k = 0; k < row.size(); ++k)
      if (used[k]) key.push_back(row[k]);
    distinct.insert(key);
  }
  for (std::size_t k = 0; k < used.size(); ++k) {
    if (!used[k]) continue;
    bool constant = std::all_of(d.x.begin(), d.x.end(), [&](const auto& row) { return row[k] == d.x[0][k]; });
    if (constant)
      os << ". Variable " << e.variables()[k] << " never varies in the data (always " << fmt(d.x[0][k])
         << ")";
  }
  if (distinct.size() < std::size_t(p))
    os << ". There are only " << distinct.size() << " distinct data points for " << p << " coefficients";
  os << ". Sample more points or drop terms from the model.";
  throw FitError(os.str());
}

// The design of a linear model, centred and scaled: coef = A * gamma, model = offset + Z * gamma.
struct Design {
  MatL X;  // raw basis values (n x p)
  VecL off;
  MatL Z;  // centred, scaled columns (unweighted)
  MatL A;  // p x p
};

Design make_design(const Expression& e, const FitData& d, const std::vector<double>& w, bool centre) {
  const int n = int(d.y.size()), p = int(e.coefficients().size());
  Design g;
  g.X.resize(n, p);
  g.off = VecL::Zero(n);
  std::vector<LD> xl(e.variables().size());
  for (int i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < xl.size(); ++k) xl[k] = d.x[std::size_t(i)][k];
    for (int j = 0; j < p; ++j)
      g.X(i, j) = e.eval<LD>(xl.data(), static_cast<const LD*>(nullptr), e.basis_nodes()[std::size_t(j)]);
    if (e.offset_node() >= 0)
      g.off(i) = e.eval<LD>(xl.data(), static_cast<const LD*>(nullptr), e.offset_node());
  }
  // The intercept: a column constant and non-zero over the data.
  int j0 = -1;
  for (int j = 0; j < p && centre; ++j)
    if (g.X(0, j) != 0 && (g.X.col(j).array() == g.X(0, j)).all()) {
      j0 = j;
      break;
    }
  LD wsum = 0;
  for (int i = 0; i < n; ++i) wsum += w[std::size_t(i)];
  g.Z = g.X;
  g.A = MatL::Identity(p, p);
  std::vector<LD> mu(std::size_t(p), 0);
  for (int j = 0; j < p; ++j) {
    if (j0 >= 0 && j != j0) {
      LD m = 0;
      for (int i = 0; i < n; ++i) m += w[std::size_t(i)] * g.X(i, j);
      mu[std::size_t(j)] = m / wsum;
      g.Z.col(j).array() -= mu[std::size_t(j)];
    }
    LD s = 0;
    for (int i = 0; i < n; ++i) s += w[std::size_t(i)] * g.Z(i, j) * g.Z(i, j);
    s = std::sqrt(s);
    if (!(s > 0) || !std::isfinite(double(s))) s = 1;  // a zero column: the rank check names it
    g.Z.col(j) /= s;
    g.A(j, j) = 1 / s;
  }
  if (j0 >= 0) {
    LD c0 = g.X(0, j0);
    for (int j = 0; j < p; ++j)
      if (j != j0) g.A(j0, j) = -mu[std::size_t(j)] * g.A(j, j) / c0;
    g.A(j0, j0) /= c0;
  }
  return g;
}

std::vector<double> to_double(const MatL& A) {
  std::vector<double> v(std::size_t(A.size()));
  for (int j = 0; j < A.rows(); ++j)
    for (int k = 0; k < A.cols(); ++k) v[std::size_t(j * A.cols() + k)] = double(A(j, k));
  return v;
}

double cond_of(const Eigen::MatrixXd& M) {
  if (M.cols() == 0) return 1;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  const auto& s = svd.singularValues();
  double mn = s(s.size() - 1);
  return mn > 0 ? s(0) / mn : std::numeric_limits<double>::max();
}

// Weighted least squares on rows `rows` of (Z, t): gamma (full rank assumed).
VecL lsq(const MatL& Z, const VecL& t, const std::vector<double>& w, const std::vector<int>& rows) {
  MatL Zw(int(rows.size()), Z.cols());
  VecL tw(int(rows.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    LD sw = std::sqrt(LD(w[std::size_t(rows[r])]));
    Zw.row(int(r)) = sw * Z.row(rows[r]);
    tw(int(r)) = sw * t(rows[r]);
  }
  Eigen::ColPivHouseholderQR<MatL> qr(Zw);
  VecL g = qr.solve(tw);
  VecL res = tw - Zw * g;  // one step of refinement
  g += qr.solve(res);
  return g;
}

struct Stats {
  double rss = 0, r2 = 0, rmse = 0;
  std::optional<double> adj;
  bool constant = false;
};

Stats stats(const std::vector<double>& y, const std::vector<double>& res, const std::vector<double>& w,
            int p) {
  Stats s;
  const std::size_t n = y.size();
  double wsum = 0, ym = 0;
  for (std::size_t i = 0; i < n; ++i) wsum += w[i], ym += w[i] * y[i];
  ym /= wsum;
  double tss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    s.rss += w[i] * res[i] * res[i];
    tss += w[i] * (y[i] - ym) * (y[i] - ym);
  }
  s.rmse = std::sqrt(s.rss / wsum);
  bool all_equal = std::all_of(y.begin(), y.end(), [&](double v) { return v == y[0]; });
  if (all_equal || tss == 0) {
    s.constant = true;
    s.r2 = s.rss <= 1e-30 * std::max(1.0, y[0] * y[0]) * double(n) ? 1.0 : 0.0;
  } else {
    s.r2 = 1 - s.rss / tss;
  }
  if (int(n) > p) s.adj = 1 - (1 - s.r2) * double(n - 1) / double(int(n) - p);
  return s;
}

std::vector<std::vector<int>> folds_of(int n, const FitOptions& o) {
  std::vector<std::vector<int>> f;
  if (o.cv == CvMethod::Loo)
    for (int i = 0; i < n; ++i) f.push_back({i});
  if (o.cv == CvMethod::KFold) {
    f.resize(std::size_t(o.folds));
    for (int i = 0; i < n; ++i) f[std::size_t(i % o.folds)].push_back(i);
  }
  return f;
}

std::vector<int> complement(int n, const std::vector<int>& out) {
  std::vector<int> in;
  for (int i = 0, k = 0; i < n; ++i) {
    if (k < int(out.size()) && out[std::size_t(k)] == i) {
      ++k;
      continue;
    }
    in.push_back(i);
  }
  return in;
}

// Bounded linear least squares: take the coefficients Ceres left at a bound as fixed, solve the others
// exactly, and accept the result only if it is feasible and satisfies the optimality (KKT) conditions. gamma
// in/out.
bool polish_bounded(const Design& g, const VecL& t, const std::vector<double>& w, const Expression& e,
                    const FitOptions& o, std::vector<double>& gamma) {
  const int n = int(g.Z.rows()), p = int(g.Z.cols());
  std::vector<int> state(std::size_t(p), 0);  // 0 free, -1 at lower, +1 at upper
  std::vector<LD> lo(std::size_t(p), -INFINITY), hi(std::size_t(p), INFINITY);
  for (int j = 0; j < p; ++j) {
    auto it = o.bounds.find(e.coefficients()[std::size_t(j)]);
    if (it == o.bounds.end()) continue;
    LD s = 1 / g.A(j, j);  // gamma = coef * s
    lo[std::size_t(j)] = it->second.first * s;
    hi[std::size_t(j)] = it->second.second * s;
    LD tol = 1e-7L * (1 + std::fabs(LD(gamma[std::size_t(j)])));
    if (std::fabs(LD(gamma[std::size_t(j)]) - lo[std::size_t(j)]) <= tol)
      state[std::size_t(j)] = -1;
    else if (std::fabs(LD(gamma[std::size_t(j)]) - hi[std::size_t(j)]) <= tol)
      state[std::size_t(j)] = 1;
  }
  VecL gm(p);
  std::vector<int> free_cols;
  VecL rhs = t;
  for (int j = 0; j < p; ++j) {
    if (state[std::size_t(j)] == 0) {
      free_cols.push_back(j);
      continue;
    }
    gm(j) = state[std::size_t(j)] < 0 ? lo[std::size_t(j)] : hi[std::size_t(j)];
    rhs -= g.Z.col(j) * gm(j);
  }
  if (!free_cols.empty()) {
    MatL Zf(n, int(free_cols.size()));
    for (std::size_t k = 0; k < free_cols.size(); ++k) Zf.col(int(k)) = g.Z.col(free_cols[k]);
    std::vector<int> rows(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) rows[std::size_t(i)] = i;
    VecL gf = lsq(Zf, rhs, w, rows);
    for (std::size_t k = 0; k < free_cols.size(); ++k) {
      int j = free_cols[k];
      if (gf(int(k)) < lo[std::size_t(j)] || gf(int(k)) > hi[std::size_t(j)]) return false;
      gm(j) = gf(int(k));
    }
  }
  VecL r = t - g.Z * gm;
  for (int j = 0; j < p; ++j) {
    if (state[std::size_t(j)] == 0) continue;
    LD grad = 0;  // -1/2 d RSS / d gamma_j
    for (int i = 0; i < n; ++i) grad += LD(w[std::size_t(i)]) * g.Z(i, j) * r(i);
    LD scale = std::sqrt(LD(w.size())) * (1 + r.norm());
    if (state[std::size_t(j)] < 0 && grad > 1e-9L * scale) return false;  // would decrease RSS by moving up
    if (state[std::size_t(j)] > 0 && grad < -1e-9L * scale) return false;
  }
  for (int j = 0; j < p; ++j) gamma[std::size_t(j)] = double(gm(j));
  return true;
}

}  // namespace

FitResult fit(const Expression& e, const FitData& d, const FitOptions& o) {
  validate(e, d, o);
  const int n = int(d.y.size()), p = int(e.coefficients().size());
  FitResult res;
  res.model = e.text();
  res.variables = e.variables();
  res.coef_names = e.coefficients();
  res.linear = e.linear();
  res.n = n;
  res.p = p;
  auto used = e.variables_used();
  for (std::size_t k = 0; k < used.size(); ++k) {
    if (!used[k]) continue;
    double lo = d.x[0][k], hi = d.x[0][k];
    for (const auto& row : d.x) lo = std::min(lo, row[k]), hi = std::max(hi, row[k]);
    res.domain[e.variables()[k]] = {lo, hi};
  }
  if (p == 0) throw FitError("the model '" + e.text() + "' has no coefficients to fit");
  if (n < p)
    throw FitError("fewer data points (" + std::to_string(n) + ") than coefficients (" + std::to_string(p) +
                   ") in the model '" + e.text() + "'");
  std::vector<double> w = d.w.empty() ? std::vector<double>(std::size_t(n), 1.0) : d.w;
  std::vector<int> all(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) all[std::size_t(i)] = i;
  auto folds = folds_of(n, o);
  res.cv_method = o.cv == CvMethod::Loo     ? "loo"
                  : o.cv == CvMethod::KFold ? "kfold" + std::to_string(o.folds)
                                            : "none";

  const bool direct = e.linear() && o.loss == Loss::None && o.bounds.empty();
  detail::CeresProblem cp;
  cp.expr = &e;
  cp.data = &d;
  cp.rows = all;
  cp.loss = o.loss;
  cp.loss_scale = o.loss_scale;
  cp.max_iterations = o.max_iterations;

  std::vector<double> cov_coef;  // p x p, scaled by sigma^2
  const double dof = double(n - p);

  if (direct) {
    // ---- linear: QR in long double on the centred, scaled design -----------------------------------------
    Design g = make_design(e, d, w, true);
    MatL Zw(n, p);
    VecL t(n), tw(n);
    for (int i = 0; i < n; ++i) {
      LD sw = std::sqrt(LD(w[std::size_t(i)]));
      Zw.row(i) = sw * g.Z.row(i);
      t(i) = LD(d.y[std::size_t(i)]) - g.off(i);
      tw(i) = sw * t(i);
    }
    check_rank(Zw, e, d, "design");
    res.cond = cond_of(Zw.cast<double>());
    VecL gamma = lsq(g.Z, t, w, all);
    VecL beta = g.A * gamma;
    res.coef.resize(std::size_t(p));
    for (int j = 0; j < p; ++j) res.coef[std::size_t(j)] = double(beta(j));
    VecL fit_l = g.off + g.Z * gamma;
    res.fitted.resize(std::size_t(n));
    res.residual.resize(std::size_t(n));
    for (int i = 0; i < n; ++i) {
      res.fitted[std::size_t(i)] = double(fit_l(i));
      res.residual[std::size_t(i)] = double(LD(d.y[std::size_t(i)]) - fit_l(i));
    }
    // Covariance (Zw^T Zw)^-1 = P R^-1 R^-T P^T, and the hat diagonal.
    Eigen::ColPivHouseholderQR<MatL> qr(Zw);
    MatL R = qr.matrixR().topLeftCorner(p, p).template triangularView<Eigen::Upper>();
    MatL Rinv = R.template triangularView<Eigen::Upper>().solve(MatL::Identity(p, p));
    MatL P = qr.colsPermutation();
    MatL covg = P * Rinv * Rinv.transpose() * P.transpose();
    MatL M = Zw * P * Rinv;
    Stats st = stats(d.y, res.residual, w, p);
    if (n > p) {
      MatL cb = g.A * covg * g.A.transpose() * LD(st.rss / dof);
      cov_coef = to_double(cb);
    }
    // Cross-validation: LOO from the hat matrix, k-fold by refits.
    if (o.cv == CvMethod::Loo) {
      double acc = 0, wsum = 0;
      bool ok = true;
      for (int i = 0; i < n; ++i) {
        double h = double(M.row(i).squaredNorm());
        if (h > 1 - 1e-10) {
          ok = false;
          break;
        }
        double ei = res.residual[std::size_t(i)] / (1 - h);
        acc += w[std::size_t(i)] * ei * ei;
        wsum += w[std::size_t(i)];
      }
      if (ok)
        res.cv_rmse = std::sqrt(acc / wsum);
      else
        res.warnings.push_back("leave-one-out undefined: a point has leverage 1 (the fit interpolates it)");
    } else if (o.cv == CvMethod::KFold) {
      double acc = 0, wsum = 0;
      bool ok = true;
      for (const auto& out : folds) {
        auto in = complement(n, out);
        MatL Zin(int(in.size()), p);
        for (std::size_t r = 0; r < in.size(); ++r) Zin.row(int(r)) = Zw.row(in[r]);
        Eigen::ColPivHouseholderQR<MatL> q(Zin);
        q.setThreshold(kRankTol);
        if (q.rank() < p) {
          ok = false;
          break;
        }
        VecL gk = lsq(g.Z, t, w, in);
        for (int i : out) {
          double ei = double(t(i) - g.Z.row(i).dot(gk));
          acc += w[std::size_t(i)] * ei * ei;
          wsum += w[std::size_t(i)];
        }
      }
      if (ok)
        res.cv_rmse = std::sqrt(acc / wsum);
      else
        res.warnings.push_back("k-fold cross-validation undefined: a training fold is rank-deficient");
    }
    res.solver = "qr";
    if (o.cross_check) {
      cp.A = to_double(g.A);
      auto cr = detail::ceres_solve(cp, std::vector<double>(std::size_t(p), 0.0), n > p);
      res.ceres_report = cr.report;
      if (!cr.usable) throw FitError("Ceres cross-check failed: " + cr.message);
      double gmax = 0, dg = 0;
      for (int j = 0; j < p; ++j) {
        gmax = std::max(gmax, std::fabs(double(gamma(j))));
        dg = std::max(dg, std::fabs(cr.gamma[std::size_t(j)] - double(gamma(j))));
      }
      res.agree_coef = gmax > 0 ? dg / gmax : dg;
      std::vector<double> bc(std::size_t(p), 0.0);
      for (int j = 0; j < p; ++j)
        for (int k = 0; k < p; ++k) bc[std::size_t(j)] += double(g.A(j, k)) * cr.gamma[std::size_t(k)];
      double ymax = 0, df = 0;
      for (int i = 0; i < n; ++i) {
        ymax = std::max(ymax, std::fabs(d.y[std::size_t(i)]));
        double fc = e.eval<double>(d.x[std::size_t(i)].data(), bc.data());
        df = std::max(df, std::fabs(fc - res.fitted[std::size_t(i)]));
      }
      res.agree_fitted = df / std::max(ymax, 1e-300);
      if (*res.agree_fitted > o.agreement_tolerance)
        throw FitError(
            "the direct (QR) and Ceres solutions disagree: max relative difference in the fitted values " +
            fmt(*res.agree_fitted) + " > " + fmt(o.agreement_tolerance) + " (Ceres: " + cr.report + ")");
      if (cr.cov_gamma && n > p) {
        double ds = 0;
        for (int j = 0; j < p; ++j) {
          double a = std::sqrt(double(covg(j, j))), b = std::sqrt((*cr.cov_gamma)[std::size_t(j * p + j)]);
          ds = std::max(ds, std::fabs(a - b) / a);
        }
        res.agree_std_error = ds;
      }
    }
  } else {
    // ---- Ceres: nonlinear models, robust losses, bounds ---------------------------------------------------
    std::vector<double> gamma0(std::size_t(p), 0.0);
    Design g;
    VecL tl;
    if (e.linear()) {
      // Scaling only (no centring), so that bounds on coefficients are bounds on gamma.
      g = make_design(e, d, w, false);
      MatL Zw(n, p);
      VecL t(n);
      for (int i = 0; i < n; ++i) {
        Zw.row(i) = std::sqrt(LD(w[std::size_t(i)])) * g.Z.row(i);
        t(i) = LD(d.y[std::size_t(i)]) - g.off(i);
      }
      check_rank(Zw, e, d, "design");
      cp.A = to_double(g.A);
      VecL g0 = lsq(g.Z, t, w, all);  // least-squares start
      for (int j = 0; j < p; ++j) gamma0[std::size_t(j)] = double(g0(j));
      tl = t;
    } else {
      cp.A.assign(std::size_t(p * p), 0.0);
      for (int j = 0; j < p; ++j) cp.A[std::size_t(j * p + j)] = 1;
      for (int j = 0; j < p; ++j) {
        auto it = o.start.find(e.coefficients()[std::size_t(j)]);
        if (it != o.start.end()) gamma0[std::size_t(j)] = it->second;
      }
    }
    if (!o.bounds.empty()) {
      cp.gamma_bounds.assign(std::size_t(p), {-detail::kInf, detail::kInf});
      for (int j = 0; j < p; ++j) {
        auto it = o.bounds.find(e.coefficients()[std::size_t(j)]);
        if (it == o.bounds.end()) continue;
        double a = cp.A[std::size_t(j * p + j)];
        cp.gamma_bounds[std::size_t(j)] = {it->second.first / a, it->second.second / a};
        gamma0[std::size_t(j)] =
            std::clamp(gamma0[std::size_t(j)], it->second.first / a, it->second.second / a);
      }
    }
    auto cr = detail::ceres_solve(cp, gamma0, n > p);
    res.ceres_report = cr.report;
    if (!cr.usable) throw FitError("Ceres could not fit the model: " + cr.message);
    if (!cr.converged) res.warnings.push_back("Ceres did not converge: " + cr.message);
    // Rank at the solution: the Jacobian, column-scaled.
    auto jac = detail::ceres_jacobian(cp, cr.gamma);
    MatL J(n, p);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < p; ++j) J(i, j) = jac[std::size_t(i * p + j)];
    for (int j = 0; j < p; ++j) {
      LD s = J.col(j).norm();
      if (s > 0) J.col(j) /= s;
    }
    check_rank(J, e, d, e.linear() ? "design" : "Jacobian at the solution");
    res.cond = cond_of(J.cast<double>());
    res.coef.assign(std::size_t(p), 0.0);
    for (int j = 0; j < p; ++j)
      for (int k = 0; k < p; ++k)
        res.coef[std::size_t(j)] += cp.A[std::size_t(j * p + k)] * cr.gamma[std::size_t(k)];
    if (e.linear() && o.loss == Loss::None && !o.bounds.empty()) {
      // Ceres' projected steps crawl along an active bound: polish with an exact solve on the active set it
      // found.
      if (polish_bounded(g, tl, w, e, o, cr.gamma)) {
        for (int j = 0; j < p; ++j)
          res.coef[std::size_t(j)] = cp.A[std::size_t(j * p + j)] * cr.gamma[std::size_t(j)];
        res.solver = "ceres+active-set";
      } else {
        res.warnings.push_back("bounded fit: the active-set polish did not verify; Ceres' solution kept");
      }
    }
    res.fitted.resize(std::size_t(n));
    res.residual.resize(std::size_t(n));
    for (int i = 0; i < n; ++i) {
      res.fitted[std::size_t(i)] = e.eval<double>(d.x[std::size_t(i)].data(), res.coef.data());
      res.residual[std::size_t(i)] = d.y[std::size_t(i)] - res.fitted[std::size_t(i)];
    }
    Stats st = stats(d.y, res.residual, w, p);
    if (n > p) {
      if (!cr.cov_gamma) {
        res.warnings.push_back(
            "Ceres could not compute the covariance (Jacobian near singular): no standard errors");
      } else {
        cov_coef.assign(std::size_t(p * p), 0.0);
        for (int j = 0; j < p; ++j)
          for (int k = 0; k < p; ++k) {
            double acc = 0;
            for (int a = 0; a < p; ++a)
              for (int b = 0; b < p; ++b)
                acc += cp.A[std::size_t(j * p + a)] * (*cr.cov_gamma)[std::size_t(a * p + b)] *
                       cp.A[std::size_t(k * p + b)];
            cov_coef[std::size_t(j * p + k)] = acc * st.rss / dof;
          }
      }
    }
    if (res.solver.empty()) res.solver = "ceres";
    // Cross-validation by refits, started from the full solution.
    if (!folds.empty()) {
      double acc = 0, wsum = 0;
      bool ok = true;
      for (const auto& out : folds) {
        detail::CeresProblem sub = cp;
        sub.rows = complement(n, out);
        if (int(sub.rows.size()) < p) {
          ok = false;
          break;
        }
        auto sr = detail::ceres_solve(sub, cr.gamma, false);
        if (!sr.usable) {
          ok = false;
          break;
        }
        std::vector<double> bc(std::size_t(p), 0.0);
        for (int j = 0; j < p; ++j)
          for (int k = 0; k < p; ++k)
            bc[std::size_t(j)] += cp.A[std::size_t(j * p + k)] * sr.gamma[std::size_t(k)];
        for (int i : out) {
          double ei = d.y[std::size_t(i)] - e.eval<double>(d.x[std::size_t(i)].data(), bc.data());
          acc += w[std::size_t(i)] * ei * ei;
          wsum += w[std::size_t(i)];
        }
      }
      if (ok)
        res.cv_rmse = std::sqrt(acc / wsum);
      else
        res.warnings.push_back("cross-validation undefined: a training fold could not be fitted");
    }
  }

  Stats st = stats(d.y, res.residual, w, p);
  res.rss = st.rss;
  res.r2 = st.r2;
  res.rmse = st.rmse;
  res.adj_r2 = st.adj;
  res.constant_response = st.constant;
  res.std_error.assign(std::size_t(p), std::nullopt);
  if (!cov_coef.empty())
    for (int j = 0; j < p; ++j)
      res.std_error[std::size_t(j)] = std::sqrt(std::max(0.0, cov_coef[std::size_t(j * p + j)]));
  if (n == p)
    res.warnings.push_back("as many coefficients as data points: the fit interpolates, no standard errors");
  for (double c : res.coef)
    if (!std::isfinite(c))
      throw FitError("the fit produced a non-finite coefficient (model '" + e.text() + "')");
  return res;
}

Json FitResult::to_json() const {
  auto opt = [](const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); };
  Json j;
  j["model"] = model;
  Json vars = Json::array();
  for (const auto& [name, range] : domain) vars.push_back(name);
  j["variables"] = vars;
  j["coefficients"] = Json::object();
  j["std_errors"] = Json::object();
  for (std::size_t k = 0; k < coef_names.size(); ++k) {
    j["coefficients"][coef_names[k]] = coef[k];
    j["std_errors"][coef_names[k]] = opt(std_error[k]);
  }
  j["coefficient_order"] = coef_names;
  j["domain"] = Json::object();
  for (const auto& [name, range] : domain) j["domain"][name] = {range.first, range.second};
  j["linear"] = linear;
  j["solver"] = solver;
  j["n"] = n;
  j["p"] = p;
  j["rss"] = rss;
  j["r2"] = r2;
  j["adj_r2"] = opt(adj_r2);
  j["rmse"] = rmse;
  j["cv_rmse"] = opt(cv_rmse);
  j["cv_method"] = cv_method;
  j["cond"] = cond;
  j["constant_response"] = constant_response;
  j["ceres_agreement"] = {
      {"coefficients", opt(agree_coef)}, {"fitted", opt(agree_fitted)}, {"std_errors", opt(agree_std_error)}};
  j["ceres_summary"] = ceres_report;
  j["warnings"] = warnings;
  return j;
}

}  // namespace dpiflow::surface
