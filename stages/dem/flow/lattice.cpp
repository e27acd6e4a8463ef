#include "stages/dem/flow/lattice.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace dpiflow::dem {

namespace {

std::string lower(std::string s) {
  for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : line) {
    if (ch == ',' || ch == ';' || ch == ' ' || ch == '\t' || ch == '\r') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

bool parse_double(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && end != s.c_str();
}

// Smallest spacing between distinct sorted values (distinct = more than 1e-9 of the extent apart).
double spacing_of(std::vector<double> v, double& lo) {
  std::sort(v.begin(), v.end());
  lo = v.front();
  const double ext = v.back() - v.front();
  if (ext <= 0) return 1.0;
  const double tol = 1e-9 * ext;
  double h = ext;
  for (std::size_t i = 1; i < v.size(); ++i) {
    const double d = v[i] - v[i - 1];
    if (d > tol) h = std::min(h, d);
  }
  return h;
}

}  // namespace

LatticeFlow LatticeFlow::from_csv(const std::string& path, double vref) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open the lattice file");
  std::stringstream ss;
  ss << f.rdbuf();
  return from_csv_text(ss.str(), path, vref);
}

LatticeFlow LatticeFlow::from_csv_text(const std::string& text, const std::string& label, double vref) {
  if (!(std::isfinite(vref) && vref > 0))
    throw std::runtime_error(label + ": the lattice reference velocity must be positive");
  int col[8] = {0, 1, 2, 3, 4, 5, -1, -1};  // x y z ux uy uz k eps
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool header_done = false;
  struct Row {
    double v[8];
    int line;
  };
  std::vector<Row> rows;
  std::size_t ncols = 0;
  bool named = false;
  while (std::getline(in, line)) {
    ++lineno;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    auto tok = split(line);
    if (!header_done) {
      header_done = true;
      double dummy;
      if (!parse_double(tok[0], dummy)) {  // header
        const std::map<std::string, int> names = {
            {"x", 0},   {"y", 1},       {"z", 2},   {"ux", 3},       {"uy", 4},       {"uz", 5},
            {"u_0", 3}, {"u_1", 4},     {"u_2", 5}, {"u:0", 3},      {"u:1", 4},      {"u:2", 5},
            {"k", 6},   {"epsilon", 7}, {"eps", 7}, {"points:0", 0}, {"points:1", 1}, {"points:2", 2}};
        for (int& c : col) c = -1;
        for (std::size_t i = 0; i < tok.size(); ++i) {
          auto it = names.find(lower(tok[i]));
          if (it != names.end() && col[it->second] < 0) col[it->second] = static_cast<int>(i);
        }
        for (int i = 0; i < 6; ++i)
          if (col[i] < 0)
            throw std::runtime_error(label + ":" + std::to_string(lineno) + ": header lacks a column for " +
                                     std::string(i < 3 ? "x,y,z" : "Ux,Uy,Uz") + " (found: " + line + ")");
        if ((col[6] < 0) != (col[7] < 0))
          throw std::runtime_error(label + ":" + std::to_string(lineno) +
                                   ": give both k and epsilon columns, or neither");
        ncols = tok.size();
        named = true;
        continue;
      }
      ncols = tok.size();
      if (ncols != 6 && ncols != 8)
        throw std::runtime_error(label + ":" + std::to_string(lineno) +
                                 ": expected 6 columns (x,y,z,Ux,Uy,Uz) or 8 "
                                 "(with k,epsilon), found " +
                                 std::to_string(ncols));
      if (ncols == 8) col[6] = 6, col[7] = 7;
    }
    if (tok.size() != ncols)
      throw std::runtime_error(label + ":" + std::to_string(lineno) + ": expected " + std::to_string(ncols) +
                               " columns, found " + std::to_string(tok.size()));
    Row r{};
    r.line = lineno;
    for (int i = 0; i < 8; ++i) {
      if (col[i] < 0) continue;
      if (!parse_double(tok[col[i]], r.v[i]) || !std::isfinite(r.v[i]))
        throw std::runtime_error(label + ":" + std::to_string(lineno) + ": column " +
                                 std::to_string(col[i] + 1) + " is not a finite number: '" + tok[col[i]] +
                                 "'");
    }
    rows.push_back(r);
  }
  (void)named;
  if (rows.empty()) throw std::runtime_error(label + ": no data rows");
  LatticeFlow lf;
  lf.Vref_ = lf.V_ = vref;
  lf.has_k_ = col[6] >= 0;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> v;
    v.reserve(rows.size());
    for (const auto& r : rows) v.push_back(r.v[a]);
    double lo;
    lf.h_[a] = spacing_of(v, lo);
    lf.origin_[a] = lo;
    double hi = *std::max_element(v.begin(), v.end());
    lf.n_[a] = static_cast<int>(std::llround((hi - lo) / lf.h_[a])) + 1;
  }
  const std::size_t total = static_cast<std::size_t>(lf.n_[0]) * lf.n_[1] * lf.n_[2];
  if (total > 200'000'000) throw std::runtime_error(label + ": lattice too large (irregular spacing?)");
  lf.u_.assign(3 * total, 0.0);
  lf.mask_.assign(total, 0);
  if (lf.has_k_) {
    lf.k_.assign(total, 0.0);
    lf.eps_.assign(total, 0.0);
  }
  std::vector<int> seen(total, 0);
  for (const auto& r : rows) {
    int idx[3];
    for (int a = 0; a < 3; ++a) {
      const double f = (r.v[a] - lf.origin_[a]) / lf.h_[a];
      idx[a] = static_cast<int>(std::llround(f));
      if (std::abs(f - idx[a]) > 1e-3)
        throw std::runtime_error(label + ":" + std::to_string(r.line) +
                                 ": point is not on the regular lattice "
                                 "(spacing " +
                                 std::to_string(lf.h_[a]) + " m along " + "xyz"[a] + ")");
    }
    const std::size_t id = lf.index(idx[0], idx[1], idx[2]);
    if (seen[id])
      throw std::runtime_error(label + ":" + std::to_string(r.line) +
                               ": duplicate lattice point (first on line " + std::to_string(seen[id]) + ")");
    seen[id] = r.line;
    lf.mask_[id] = 1;
    for (int a = 0; a < 3; ++a) lf.u_[3 * id + a] = r.v[3 + a];
    if (lf.has_k_) {
      lf.k_[id] = r.v[6];
      lf.eps_[id] = r.v[7];
    }
  }
  lf.count_ = rows.size();
  return lf;
}

FlowSample LatticeFlow::at(const Eigen::Vector3d& x, double /*t*/) const {
  FlowSample out;
  int i0[3];
  double w1[3];
  for (int a = 0; a < 3; ++a) {
    const double f = (x[a] - origin_[a]) / h_[a];
    if (n_[a] == 1) {
      if (std::abs(f) > 0.5) {
        out.fluid = false;
        return out;
      }
      i0[a] = 0;
      w1[a] = 0;
      continue;
    }
    if (f < 0 || f > n_[a] - 1) {
      out.fluid = false;
      return out;
    }
    i0[a] = std::min(static_cast<int>(std::floor(f)), n_[a] - 2);
    w1[a] = f - i0[a];
  }
  double wsum = 0, k = 0, e = 0;
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  double best_w = -1;
  std::size_t best = 0;
  for (int c = 0; c < 8; ++c) {
    const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
    if ((di && n_[0] == 1) || (dj && n_[1] == 1) || (dk && n_[2] == 1)) continue;
    const std::size_t id = index(i0[0] + di, i0[1] + dj, i0[2] + dk);
    if (!mask_[id]) continue;
    const double w = (di ? w1[0] : 1 - w1[0]) * (dj ? w1[1] : 1 - w1[1]) * (dk ? w1[2] : 1 - w1[2]);
    if (w > best_w) best_w = w, best = id;
    wsum += w;
    u += w * Eigen::Vector3d(u_[3 * id], u_[3 * id + 1], u_[3 * id + 2]);
    if (has_k_) k += w * k_[id], e += w * eps_[id];
  }
  if (best_w < 0) {
    out.fluid = false;
    return out;
  }
  if (wsum < 1e-12) {  // on a face/edge of solid corners: nearest fluid node
    u = Eigen::Vector3d(u_[3 * best], u_[3 * best + 1], u_[3 * best + 2]);
    k = has_k_ ? k_[best] : 0;
    e = has_k_ ? eps_[best] : 0;
    wsum = 1;
  }
  const double s = V_ / Vref_;
  out.u = (s / wsum) * u;
  out.k = s * s * k / wsum;
  out.epsilon = s * s * s * e / wsum;
  return out;
}

}  // namespace dpiflow::dem
