// `dpiflow fit data.csv --model "..." --response y`: the surface stage's fitter on any CSV with a header row.
// The model's variables are the CSV columns it names; every other identifier is a coefficient.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "engine/cli/commands.hpp"
#include "stages/surface/fit.hpp"

namespace dpiflow::cli {
namespace {

struct FitArgs {
  std::string file, model, response, weights, loss = "none", cv = "loo", format = "table";
  std::vector<std::string> bounds, starts;
};

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<std::vector<std::string>> cells;  // the text of each cell, for messages
  std::vector<int> lines;                       // 1-based line of each row
};

std::string trim(const std::string& s) {
  auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  auto e = s.find_last_not_of(" \t\r");
  std::string t = s.substr(b, e - b + 1);
  if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = t.substr(1, t.size() - 2);
  return t;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

class BadInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Non-numeric cells become NaN, refused by check_numbers only if the model uses that column (with file:line).
Csv read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw BadInput(path + ": cannot open the file");
  Csv csv;
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    auto cells = split(line);
    if (csv.header.empty()) {
      for (std::size_t k = 0; k < cells.size(); ++k) {
        if (cells[k].empty())
          throw BadInput(path + ":" + std::to_string(ln) + ": column " + std::to_string(k + 1) +
                         " of the header has no name");
        for (std::size_t m = 0; m < k; ++m)
          if (cells[m] == cells[k])
            throw BadInput(path + ":" + std::to_string(ln) + ": column '" + cells[k] + "' appears twice");
      }
      csv.header = cells;
      continue;
    }
    if (cells.size() != csv.header.size())
      throw BadInput(path + ":" + std::to_string(ln) + ": " + std::to_string(cells.size()) +
                     " fields, the header has " + std::to_string(csv.header.size()));
    std::vector<double> row;
    for (const auto& c : cells) {
      char* end = nullptr;
      double v = std::strtod(c.c_str(), &end);
      row.push_back(!c.empty() && end && *end == '\0' && std::isfinite(v) ? v : std::nan(""));
    }
    csv.rows.push_back(std::move(row));
    csv.cells.push_back(std::move(cells));
    csv.lines.push_back(ln);
  }
  if (csv.header.empty()) throw BadInput(path + ": empty file (expected a header row)");
  if (csv.rows.empty()) throw BadInput(path + ": no data rows after the header");
  return csv;
}

std::size_t column(const Csv& csv, const std::string& name, const std::string& what) {
  for (std::size_t k = 0; k < csv.header.size(); ++k)
    if (csv.header[k] == name) return k;
  std::string msg = what + " '" + name + "' is not a column of the CSV";
  auto hint = nearest(name, csv.header);
  if (!hint.empty()) msg += " (did you mean '" + hint + "'?)";
  msg += "; columns:";
  for (const auto& h : csv.header) msg += " " + h;
  throw BadInput(msg);
}

std::string column_list(const Csv& csv) {
  std::string out;
  for (const auto& h : csv.header) out += (out.empty() ? "" : ", ") + h;
  return out;
}

// Every cell of the columns the fit reads must be a finite number.
void check_numbers(const Csv& csv, const std::string& path, const std::vector<std::size_t>& cols) {
  for (std::size_t i = 0; i < csv.rows.size(); ++i)
    for (std::size_t k : cols)
      if (std::isnan(csv.rows[i][k]))
        throw BadInput(path + ":" + std::to_string(csv.lines[i]) + ": column '" + csv.header[k] +
                       "' (field " + std::to_string(k + 1) + ") holds '" + csv.cells[i][k] +
                       "', not a finite number");
}

// A name of the model that is not a column is a coefficient. Refuses the model when that is surely not what
// was meant: no column used at all, or a product of two coefficients (the second one is then usually a
// misspelt column).
void check_variables(const surface::Expression& e, const Csv& csv) {
  const auto used = e.variables_used();
  if (std::find(used.begin(), used.end(), true) == used.end()) {
    std::string names;
    for (const auto& c : e.coefficients()) names += (names.empty() ? "'" : ", '") + c + "'";
    throw BadInput("--model uses no column of the CSV as a variable (" + names +
                   (e.coefficients().size() == 1 ? " is a coefficient" : " are all coefficients") +
                   "); columns: " + column_list(csv));
  }
  const auto& nodes = e.nodes();
  for (const auto& n : nodes) {
    if (n.op != surface::Op::Mul) continue;
    const auto& a = nodes[std::size_t(n.a)];
    const auto& b = nodes[std::size_t(n.b)];
    if (a.op != surface::Op::Coef || b.op != surface::Op::Coef) continue;
    const std::string& va = e.coefficients()[std::size_t(a.index)];
    const std::string& vb = e.coefficients()[std::size_t(b.index)];
    std::string msg = "--model: '" + vb + "' is not a column of the CSV, so '" + va + "*" + vb +
                      "' is a product of two coefficients (not identifiable)";
    const auto hint = nearest(vb, csv.header);
    if (!hint.empty()) msg += "; did you mean the column '" + hint + "'?";
    throw BadInput(msg + "; columns: " + column_list(csv));
  }
}

std::pair<std::string, std::string> key_value(const std::string& s, const std::string& opt) {
  auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0) throw BadInput(opt + " '" + s + "': expected NAME=VALUE");
  return {s.substr(0, eq), s.substr(eq + 1)};
}

double number(const std::string& s, const std::string& what) {
  char* end = nullptr;
  double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') throw BadInput(what + ": '" + s + "' is not a number");
  return v;
}

std::string opt_str(const std::optional<double>& v) {
  if (!v) return "-";
  std::ostringstream os;
  os << std::setprecision(6) << *v;
  return os.str();
}

int run_fit(const FitArgs& a) {
  using namespace dpiflow::surface;
  try {
    Csv csv = read_csv(a.file);
    Expression e;
    try {
      e = Expression::parse(a.model, csv.header);
    } catch (const ExpressionError& err) {
      std::cerr << "dpiflow: error: --model: " << err.what() << "\n  " << a.model << "\n  "
                << std::string(std::size_t(std::max(0, err.column() - 1)), ' ') << "^\n";
      return kBadInput;
    }
    std::size_t ycol = column(csv, a.response, "--response");
    if (e.variables_used()[ycol])
      throw BadInput("the response '" + a.response + "' appears in the model as a variable");
    for (const auto& c : e.coefficients()) {
      auto hint = nearest(c, csv.header);
      if (!hint.empty() && c.size() > 2)
        std::cerr << "dpiflow: note: '" << c << "' is taken as a coefficient (did you mean the column '"
                  << hint << "'?)\n";
    }
    check_variables(e, csv);
    FitOptions o;
    std::string loss = a.loss;
    auto colon = loss.find(':');
    if (colon != std::string::npos) {
      o.loss_scale = number(loss.substr(colon + 1), "--loss scale");
      loss = loss.substr(0, colon);
    }
    if (loss == "huber")
      o.loss = Loss::Huber;
    else if (loss == "cauchy")
      o.loss = Loss::Cauchy;
    else if (loss != "none")
      throw BadInput("--loss '" + a.loss + "': expected none, huber[:scale] or cauchy[:scale]");
    if (a.cv == "loo")
      o.cv = CvMethod::Loo;
    else if (a.cv == "none")
      o.cv = CvMethod::None;
    else if (a.cv.rfind("kfold", 0) == 0) {
      o.cv = CvMethod::KFold;
      if (a.cv.size() > 5) {
        if (a.cv[5] != ':') throw BadInput("--cv '" + a.cv + "': expected loo, none or kfold[:K]");
        o.folds = int(number(a.cv.substr(6), "--cv folds"));
      }
    } else {
      throw BadInput("--cv '" + a.cv + "': expected loo, none or kfold[:K]");
    }
    for (const auto& b : a.bounds) {
      auto [name, range] = key_value(b, "--bound");
      auto c = range.find(':');
      if (c == std::string::npos) throw BadInput("--bound '" + b + "': expected NAME=LOWER:UPPER");
      double lo = c == 0 ? -INFINITY : number(range.substr(0, c), "--bound " + name);
      double hi = c + 1 == range.size() ? INFINITY : number(range.substr(c + 1), "--bound " + name);
      o.bounds[name] = {lo, hi};
    }
    for (const auto& s : a.starts) {
      auto [name, v] = key_value(s, "--start");
      o.start[name] = number(v, "--start " + name);
    }
    FitData d;
    std::size_t wcol = a.weights.empty() ? 0 : column(csv, a.weights, "--weights");
    std::vector<std::size_t> read_cols{ycol};
    if (!a.weights.empty()) read_cols.push_back(wcol);
    for (std::size_t k = 0; k < e.variables_used().size(); ++k)
      if (e.variables_used()[k]) read_cols.push_back(k);
    check_numbers(csv, a.file, read_cols);
    for (std::size_t i = 0; i < csv.rows.size(); ++i) {
      d.x.push_back(csv.rows[i]);
      d.y.push_back(csv.rows[i][ycol]);
      if (!a.weights.empty()) d.w.push_back(csv.rows[i][wcol]);
      d.point_labels.push_back(a.file + ":" + std::to_string(csv.lines[i]));
    }
    FitResult f = fit(e, d, o);

    if (a.format == "json") {
      Json j = f.to_json();
      j["file"] = a.file;
      j["response"] = a.response;
      j["residuals"] = f.residual;
      std::cout << j.dump(2) << "\n";
      return kOk;
    }
    std::cout << "model     " << a.response << " ~ " << f.model << "\n";
    std::cout << "solver    " << f.solver
              << (f.linear ? (f.solver == "qr" ? " (linear: direct QR in long double, cross-checked by Ceres)"
                                               : " (linear)")
                           : " (nonlinear)")
              << "\n";
    std::cout << "data      n = " << f.n << ", p = " << f.p << ", from " << a.file << "\n\n";
    std::size_t w = 11;
    for (const auto& c : f.coef_names) w = std::max(w, c.size() + 2);
    std::cout << std::left << std::setw(int(w)) << "coefficient" << std::right << std::setw(24) << "value"
              << std::setw(16) << "std_error"
              << "\n";
    for (std::size_t k = 0; k < f.coef.size(); ++k) {
      std::ostringstream v;
      v << std::setprecision(15) << f.coef[k];
      std::cout << std::left << std::setw(int(w)) << f.coef_names[k] << std::right << std::setw(24) << v.str()
                << std::setw(16) << opt_str(f.std_error[k]) << "\n";
    }
    std::cout << "\nR^2 " << opt_str(f.r2) << "   adj R^2 " << opt_str(f.adj_r2) << "   RMSE "
              << opt_str(f.rmse) << "   CV RMSE (" << f.cv_method << ") " << opt_str(f.cv_rmse) << "\n";
    std::cout << "condition number (centred, scaled design) " << opt_str(f.cond) << "\n";
    if (f.agree_fitted)
      std::cout << "Ceres vs QR: fitted values agree to " << opt_str(f.agree_fitted)
                << " (relative), coefficients to " << opt_str(f.agree_coef) << ", standard errors to "
                << opt_str(f.agree_std_error) << "\n";
    std::cout << "domain   ";
    for (const auto& [name, r] : f.domain)
      std::cout << " " << name << " in [" << r.first << ", " << r.second << "]";
    std::cout << "\n" << f.ceres_report << "\n";
    for (const auto& wmsg : f.warnings) std::cout << "warning: " << wmsg << "\n";
    return kOk;
  } catch (const BadInput& e) {
    std::cerr << "dpiflow: error: " << e.what() << "\n";
    return kBadInput;
  } catch (const surface::FitError& e) {
    std::cerr << "dpiflow: error: cannot fit: " << e.what() << "\n";
    return kBadInput;
  }
}

CommandRegistrar reg("fit", 60, [](CLI::App& app, AppContext&) {
  auto* sub = app.add_subcommand("fit", "Fit a model expression to a CSV (the surface stage's fitter)");
  auto a = std::make_shared<FitArgs>();
  sub->add_option("file", a->file, "CSV file with a header row")->required();
  sub->add_option("--model", a->model, "model, e.g. \"a + b*v + c*theta + d*v^2 + e*theta^2\"")->required();
  sub->add_option("--response,-y", a->response, "column to fit")->required();
  sub->add_option("--weights", a->weights, "column of point weights (> 0)");
  sub->add_option("--loss", a->loss, "none, huber[:scale] or cauchy[:scale]")->capture_default_str();
  sub->add_option("--cv", a->cv, "cross-validation: loo, kfold[:K] or none")->capture_default_str();
  sub->add_option("--bound", a->bounds, "NAME=LOWER:UPPER (either side may be empty)");
  sub->add_option("--start", a->starts, "NAME=VALUE start value for a nonlinear model");
  sub->add_option("--format", a->format, "table or json")
      ->check(CLI::IsMember({"table", "json"}))
      ->capture_default_str();
  return std::function<int()>([a]() { return run_fit(*a); });
});

}  // namespace
}  // namespace dpiflow::cli
