// Units: a small dimensional parser. A unit expression is a product of symbols with optional integer powers,
// separated by '*', '·' or spaces, '/' dividing by the next factor, parentheses grouping: "kg/m^3", "Pa s",
// "J/(kg*K)", "1/s". Each symbol is a named unit ("min", "rpm", "eV") or an SI prefix + a prefixable unit
// ("um", "kPa", "mJ"). Dimensions are exponents of kg, m, s, K, A, mol and a separate angle dimension (rad),
// so that "45 deg" is accepted only where an angle is expected. The table is documented in docs/units.md.
#include "engine/core/units.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "engine/core/registry.hpp"

namespace dpiflow {
namespace {

constexpr int kDims = 7;  // kg, m, s, K, A, mol, rad
using Dim = std::array<int, kDims>;

struct Unit {
  double factor = 1;  // value in SI of one of this unit
  Dim dim{};
};

Unit mul(const Unit& a, const Unit& b, int sign) {
  Unit u;
  u.factor = sign > 0 ? a.factor * b.factor : a.factor / b.factor;
  for (int i = 0; i < kDims; ++i) u.dim[i] = a.dim[i] + sign * b.dim[i];
  return u;
}

Unit power(const Unit& a, int p) {
  Unit u;
  u.factor = std::pow(a.factor, p);
  for (int i = 0; i < kDims; ++i) u.dim[i] = a.dim[i] * p;
  return u;
}

constexpr Dim D(int kg, int m, int s, int K = 0, int A = 0, int mol = 0, int rad = 0) {
  return Dim{kg, m, s, K, A, mol, rad};
}

struct Named {
  Unit unit;
  bool prefixable;
};

const std::map<std::string, Named, std::less<>>& named_units() {
  static const std::map<std::string, Named, std::less<>> table = [] {
    constexpr double pi = std::numbers::pi;
    std::map<std::string, Named, std::less<>> t;
    t["m"] = {{1, D(0, 1, 0)}, true};
    t["g"] = {{1e-3, D(1, 0, 0)}, true};
    t["s"] = {{1, D(0, 0, 1)}, true};
    t["K"] = {{1, D(0, 0, 0, 1)}, false};
    t["A"] = {{1, D(0, 0, 0, 0, 1)}, true};
    t["mol"] = {{1, D(0, 0, 0, 0, 0, 1)}, true};
    t["rad"] = {{1, D(0, 0, 0, 0, 0, 0, 1)}, true};
    t["deg"] = {{pi / 180, D(0, 0, 0, 0, 0, 0, 1)}, false};
    t["°"] = t["deg"];
    t["rpm"] = {{2 * pi / 60, D(0, 0, -1, 0, 0, 0, 1)}, false};
    t["Hz"] = {{1, D(0, 0, -1)}, true};
    t["N"] = {{1, D(1, 1, -2)}, true};
    t["Pa"] = {{1, D(1, -1, -2)}, true};
    t["bar"] = {{1e5, D(1, -1, -2)}, true};
    t["J"] = {{1, D(1, 2, -2)}, true};
    t["W"] = {{1, D(1, 2, -3)}, true};
    t["eV"] = {{1.602176634e-19, D(1, 2, -2)}, true};
    t["L"] = {{1e-3, D(0, 3, 0)}, true};
    t["l"] = t["L"];
    t["min"] = {{60, D(0, 0, 1)}, false};
    t["h"] = {{3600, D(0, 0, 1)}, false};
    t["%"] = {{0.01, D(0, 0, 0)}, false};
    return t;
  }();
  return table;
}

const std::vector<std::pair<std::string, double>>& prefixes() {
  static const std::vector<std::pair<std::string, double>> p = {{"p", 1e-12},
                                                                {"n", 1e-9},
                                                                {"u", 1e-6},
                                                                {"µ", 1e-6} /* U+00B5 */,
                                                                {"μ", 1e-6} /* U+03BC */,
                                                                {"m", 1e-3},
                                                                {"c", 1e-2},
                                                                {"k", 1e3},
                                                                {"M", 1e6},
                                                                {"G", 1e9}};
  return p;
}

// Every symbol we accept (for "did you mean" hints).
const std::vector<std::string>& all_symbols() {
  static const std::vector<std::string> all = [] {
    std::vector<std::string> v;
    for (const auto& [name, n] : named_units()) {
      v.push_back(name);
      if (!n.prefixable) continue;
      for (const auto& [p, f] : prefixes())
        if (p != "µ" && p != "μ") v.push_back(p + name);
    }
    return v;
  }();
  return all;
}

std::optional<Unit> lookup_symbol(std::string_view sym) {
  const auto& t = named_units();
  if (auto it = t.find(sym); it != t.end()) return it->second.unit;
  for (const auto& [p, f] : prefixes()) {
    if (sym.size() <= p.size() || sym.substr(0, p.size()) != p) continue;
    auto it = t.find(sym.substr(p.size()));
    if (it != t.end() && it->second.prefixable) {
      Unit u = it->second.unit;
      u.factor *= f;
      return u;
    }
  }
  return std::nullopt;
}

// Recursive-descent parser over a unit expression.
class UnitParser {
 public:
  explicit UnitParser(std::string_view s) : s_(s) {}

  std::optional<Unit> parse(std::string* error) {
    skip_space();
    if (at_end()) return Unit{};  // empty: dimensionless
    auto u = expr(error);
    if (!u) return std::nullopt;
    skip_space();
    if (!at_end()) return fail(error, "unexpected '" + std::string(s_.substr(pos_, 1)) + "' in unit");
    return u;
  }

 private:
  std::string_view s_;
  std::size_t pos_ = 0;

  bool at_end() const { return pos_ >= s_.size(); }
  void skip_space() {
    while (!at_end() && (s_[pos_] == ' ' || s_[pos_] == '\t')) ++pos_;
  }
  static std::optional<Unit> fail(std::string* error, const std::string& msg) {
    if (error && error->empty()) *error = msg;
    return std::nullopt;
  }
  bool is_mul_dot() const { return s_.substr(pos_, 2) == "\xC2\xB7"; }  // '·'

  std::optional<Unit> expr(std::string* error) {
    auto left = term(error);
    if (!left) return std::nullopt;
    while (true) {
      const std::size_t save = pos_;
      skip_space();
      if (at_end() || s_[pos_] == ')') {
        pos_ = save;
        skip_space();
        return left;
      }
      int sign = 1;
      if (s_[pos_] == '*') {
        ++pos_;
      } else if (is_mul_dot()) {
        pos_ += 2;
      } else if (s_[pos_] == '/') {
        ++pos_;
        sign = -1;
      } else if (pos_ == save) {
        return fail(error, "unexpected '" + std::string(s_.substr(pos_, 1)) + "' in unit");
      }  // else: a space was the multiplication
      skip_space();
      auto right = term(error);
      if (!right) return std::nullopt;
      left = mul(*left, *right, sign);
    }
  }

  std::optional<Unit> term(std::string* error) {
    std::optional<Unit> base;
    if (at_end()) return fail(error, "unit ends unexpectedly");
    if (s_[pos_] == '(') {
      ++pos_;
      skip_space();
      base = expr(error);
      if (!base) return std::nullopt;
      skip_space();
      if (at_end() || s_[pos_] != ')') return fail(error, "missing ')' in unit");
      ++pos_;
    } else if (s_[pos_] == '1') {
      ++pos_;
      base = Unit{};
    } else {
      const std::size_t start = pos_;
      while (!at_end()) {
        const unsigned char c = static_cast<unsigned char>(s_[pos_]);
        if (std::isalpha(c) || c == '%' || (c >= 0x80 && !is_mul_dot()))
          ++pos_;
        else
          break;
      }
      if (pos_ == start) return fail(error, "unexpected '" + std::string(s_.substr(pos_, 1)) + "' in unit");
      const std::string sym(s_.substr(start, pos_ - start));
      base = lookup_symbol(sym);
      if (!base) {
        std::string msg = "unknown unit '" + sym + "'";
        std::string hint;
        for (const auto& c : all_symbols())  // a case slip first ("Kg" -> "kg"), then the nearest spelling
          if (hint.empty() && c.size() == sym.size() &&
              std::equal(c.begin(), c.end(), sym.begin(), [](char a, char b) {
                return std::tolower(static_cast<unsigned char>(a)) ==
                       std::tolower(static_cast<unsigned char>(b));
              }))
            hint = c;
        if (hint.empty()) hint = nearest(sym, all_symbols());
        if (!hint.empty()) msg += " (did you mean '" + hint + "'?)";
        return fail(error, msg);
      }
    }
    if (!at_end() && s_[pos_] == '^') {
      ++pos_;
      int p = 0;
      const char* b = s_.data() + pos_;
      auto [ptr, ec] = std::from_chars(b, s_.data() + s_.size(), p);
      if (ec != std::errc() || ptr == b) return fail(error, "expected an integer power after '^'");
      pos_ += static_cast<std::size_t>(ptr - b);
      base = power(*base, p);
    }
    return base;
  }
};

std::optional<Unit> parse_unit(std::string_view text, std::string* error) {
  // Workflows repeat the same few unit texts many times: cache the successful parses (per thread).
  thread_local std::map<std::string, Unit, std::less<>> cache;
  if (auto it = cache.find(text); it != cache.end()) return it->second;
  auto u = UnitParser(text).parse(error);
  if (u) {
    if (cache.size() > 4096) cache.clear();
    cache.emplace(std::string(text), *u);
  }
  return u;
}

std::string dim_name(const Dim& d) {
  static const std::vector<std::pair<Dim, const char*>> names = {
      {D(0, 0, 0), "dimensionless"},
      {D(0, 1, 0), "length"},
      {D(1, 0, 0), "mass"},
      {D(0, 0, 1), "time"},
      {D(0, 0, 0, 1), "temperature"},
      {D(0, 0, 0, 0, 1), "current"},
      {D(0, 0, 0, 0, 0, 1), "amount of substance"},
      {D(0, 0, 0, 0, 0, 0, 1), "angle"},
      {D(0, 1, -1), "velocity"},
      {D(0, 1, -2), "acceleration"},
      {D(0, 2, 0), "area"},
      {D(0, 3, 0), "volume"},
      {D(0, 3, -1), "volume flow rate"},
      {D(1, 0, -1), "mass flow rate"},
      {D(1, -3, 0), "density"},
      {D(0, 0, -1), "frequency"},
      {D(0, 0, -1, 0, 0, 0, 1), "angular velocity"},
      {D(1, 1, -2), "force"},
      {D(1, -1, -2), "pressure"},
      {D(1, 2, -2), "energy"},
      {D(1, 2, -3), "power"},
      {D(1, 0, -2), "surface energy"},
      {D(1, -1, -1), "dynamic viscosity"},
      {D(0, 2, -1), "kinematic viscosity"},
  };
  for (const auto& [dim, name] : names)
    if (dim == d) return name;
  static const char* base[kDims] = {"kg", "m", "s", "K", "A", "mol", "rad"};
  std::string out;
  for (int i = 0; i < kDims; ++i) {
    if (!d[i]) continue;
    if (!out.empty()) out += "*";
    out += base[i];
    if (d[i] != 1) out += "^" + std::to_string(d[i]);
  }
  return "quantity of dimension " + out;
}

std::string article(const std::string& noun) {
  if (noun == "dimensionless") return "dimensionless";
  const char c = noun.empty() ? 'x' : noun[0];
  return (std::string("aeiou").find(c) != std::string::npos ? "an " : "a ") + noun;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

}  // namespace

std::optional<double> unit_factor(const std::string& unit, const std::string& si_unit) {
  auto u = parse_unit(unit, nullptr);
  auto t = parse_unit(si_unit, nullptr);
  if (!u || !t || u->dim != t->dim) return std::nullopt;
  return u->factor / t->factor;
}

std::optional<double> parse_quantity(const std::string& text, const std::string& si_unit,
                                     std::string* error) {
  std::string local;
  std::string* err = error ? error : &local;
  err->clear();
  const std::string_view s = trim(text);
  if (s.empty()) {
    *err = "empty value, expected a number";
    return std::nullopt;
  }
  double value = 0;
  const char* begin = s.data();
  const char* end = s.data() + s.size();
  const char* numstart = begin + (*begin == '+' ? 1 : 0);
  auto [ptr, ec] = std::from_chars(numstart, end, value);
  if (ec == std::errc::result_out_of_range) {
    *err = "number '" + std::string(s) + "' is out of range";
    return std::nullopt;
  }
  if (ec != std::errc() || ptr == numstart) {
    *err = "'" + std::string(s) + "' is not a number (expected a number, optionally followed by a unit)";
    return std::nullopt;
  }
  if (!std::isfinite(value)) {
    *err = "'" + std::string(s) + "' is not a finite number";
    return std::nullopt;
  }
  const std::string_view unit_text = trim(std::string_view(ptr, static_cast<std::size_t>(end - ptr)));
  auto target = parse_unit(si_unit, nullptr);
  if (!target) throw std::logic_error("bad SI unit in a parameter declaration: '" + si_unit + "'");
  if (unit_text.empty()) return value;  // bare numbers are SI
  auto u = parse_unit(unit_text, err);
  if (!u) return std::nullopt;
  if (u->dim != target->dim) {
    *err = "unit '" + std::string(unit_text) + "' is " + article(dim_name(u->dim)) + ", expected " +
           article(dim_name(target->dim)) + (si_unit.empty() ? "" : " (" + si_unit + ")");
    return std::nullopt;
  }
  return value * u->factor / target->factor;
}

double quantity(const Json& value, const std::string& si_unit) {
  if (value.is_number()) return value.get<double>();
  if (value.is_string()) {
    std::string error;
    auto v = parse_quantity(value.get<std::string>(), si_unit, &error);
    if (!v) throw std::invalid_argument(error);
    return *v;
  }
  throw std::invalid_argument("expected a number or a quantity with a unit, got " + value.dump());
}

double canonical_double(double v) {
  if (!std::isfinite(v)) return v;
  if (v == 0) return 0.0;  // also turns -0 into 0
  // 15 significant digits: the value printed as "%.14e" (exactly rounded) and read back
  char buf[40];
  auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific, 14);
  double r = 0;
  std::from_chars(buf, res.ptr, r);
  return r;
}

std::string format_quantity(double si, const std::string& display_unit) {
  double v = si;
  if (!display_unit.empty()) {
    auto u = parse_unit(display_unit, nullptr);
    if (u) v = si / u->factor;
  }
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  std::string out = buf;
  if (!display_unit.empty()) out += " " + display_unit;
  return out;
}

double to_display(double si, const std::string& display_unit) {
  if (display_unit.empty()) return si;
  auto u = parse_unit(display_unit, nullptr);
  return u ? canonical_double(si / u->factor) : si;
}

std::string format_number(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v < 0 ? "-inf" : "inf");
  v = canonical_double(v);
  if (v == 0) return "0";
  // the shortest digits that read back as v, then fixed or scientific as %g would choose with that many
  // significant digits (at least 6, so that 100 and 2000 stay fixed)
  char sci[40];
  auto r = std::to_chars(sci, sci + sizeof sci, v, std::chars_format::scientific);
  const std::string s(sci, r.ptr);
  const auto e = s.find('e');
  int digits = 0;
  for (std::size_t i = 0; i < e; ++i)
    if (std::isdigit(static_cast<unsigned char>(s[i]))) ++digits;
  const int exponent = std::stoi(s.substr(e + 1));
  if (exponent < -4 || exponent >= std::max(digits, 6)) return s;
  char fixed[400];
  r = std::to_chars(fixed, fixed + sizeof fixed, v, std::chars_format::fixed);
  return std::string(fixed, r.ptr);
}

}  // namespace dpiflow
