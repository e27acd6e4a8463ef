// Accuracy against cost (tradeoff.hpp).
#include "store/tradeoff.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace dpiflow::store {
namespace {

std::size_t column_index(const Table& t, const std::string& name) {
  const auto it = std::find(t.columns.begin(), t.columns.end(), name);
  if (it == t.columns.end()) throw QueryError("tradeoff: no column '" + name + "' in the rows");
  return static_cast<std::size_t>(it - t.columns.begin());
}

// Knob values in their order: numbers ascending, then strings; equal values are one group.
struct KnobLess {
  bool operator()(const Json& a, const Json& b) const {
    if (a.is_number() != b.is_number()) return a.is_number();
    if (a.is_number()) return a.get<double>() < b.get<double>();
    return a.get<std::string>() < b.get<std::string>();
  }
};

struct Stats {
  std::size_t n = 0;
  double mean = 0, sd = 0, median = 0;
};

Stats stats_of(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(s.n);
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = s.n > 1 ? std::sqrt(ss / static_cast<double>(s.n - 1)) : 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t h = s.n / 2;
  s.median = s.n % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
  return s;
}

// A statistic as a cell: NULL unless finite (an infinite input gives no number to compare, not "inf")
Json number_or_null(double x) {
  return std::isfinite(x) ? Json(x) : Json(nullptr);
}

struct Group {
  std::size_t rows = 0;
  std::vector<std::vector<double>> values;  // per compared column, its non-null values
};
using Groups = std::map<Json, Group, KnobLess>;  // one point's groups, by knob value

// Lexicographic order of points (the values of the --group columns), each value ordered as a knob.
struct PointLess {
  bool operator()(const std::vector<Json>& a, const std::vector<Json>& b) const {
    return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end(), KnobLess{});
  }
};

std::string point_text(const TradeoffSpec& spec, const std::vector<Json>& point) {
  std::string t;
  for (std::size_t g = 0; g < point.size(); ++g)
    t += (g ? ", " : " at ") + spec.group[g] + " = " + point[g].dump();
  return t;
}

// The reference group of one point (see TradeoffSpec::reference).
Groups::const_iterator reference_of(const Groups& groups, const TradeoffSpec& spec,
                                    const std::string& where) {
  if (!spec.reference) return groups.begin();
  const Json& want = *spec.reference;
  auto ref = groups.end();
  if (want.is_number()) {
    const double x = want.get<double>();
    double best = INFINITY;
    for (auto it = groups.begin(); it != groups.end(); ++it) {
      if (!it->first.is_number()) continue;
      const double d = std::abs(it->first.get<double>() - x);
      if (d <= 0.01 * std::abs(x) && d < best) {
        best = d;
        ref = it;
      }
    }
  } else {
    ref = groups.find(want);
  }
  if (ref == groups.end()) {
    std::string have;
    for (const auto& [k, v] : groups) have += (have.empty() ? "" : ", ") + k.dump();
    throw QueryError("tradeoff: no group with " + spec.by + " = " + want.dump() +
                     (want.is_number() ? " (within 1%)" : "") + where + "; the groups are " + have);
  }
  return ref;
}

}  // namespace

Table tradeoff_table(const Table& rows, const TradeoffSpec& spec) {
  if (spec.by.empty()) throw QueryError("tradeoff: no knob column (--by)");
  if (spec.responses.empty() && spec.costs.empty())
    throw QueryError("tradeoff: no response or cost column to compare");
  const std::size_t kb = column_index(rows, spec.by);
  std::vector<std::size_t> kg, kr, kc;
  for (const auto& g : spec.group) kg.push_back(column_index(rows, g));
  for (const auto& r : spec.responses) kr.push_back(column_index(rows, r));
  for (const auto& c : spec.costs) kc.push_back(column_index(rows, c));

  // group the rows: per point, per knob value
  const std::size_t ncol = kr.size() + kc.size();
  std::map<std::vector<Json>, Groups, PointLess> points;
  for (std::size_t i = 0; i < rows.rows.size(); ++i) {
    const auto& row = rows.rows[i];
    auto no_value = [&](const std::string& what) {
      return QueryError("tradeoff: row " + std::to_string(i + 1) + " has no value of the " + what);
    };
    std::vector<Json> point;
    for (std::size_t g = 0; g < kg.size(); ++g) {
      point.push_back(row[kg[g]]);
      if (!point.back().is_number() && !point.back().is_string())
        throw no_value("group column '" + spec.group[g] + "'");
    }
    const Json& knob = row[kb];
    if (!knob.is_number() && !knob.is_string()) throw no_value("knob '" + spec.by + "'");
    Group& g = points[point][knob];
    g.values.resize(ncol);
    ++g.rows;
    for (std::size_t c = 0; c < ncol; ++c) {
      const std::size_t col = c < kr.size() ? kr[c] : kc[c - kr.size()];
      const Json& v = row[col];
      if (v.is_null()) continue;
      if (!v.is_number())
        throw QueryError("tradeoff: column '" + rows.columns[col] + "' is not numeric (row " +
                         std::to_string(i + 1) + ": " + v.dump() + ")");
      g.values[c].push_back(v.get<double>());
    }
  }

  Table out;
  out.columns = spec.group;
  out.columns.insert(out.columns.end(), {spec.by, "n", "reference"});
  for (const auto& r : spec.responses)
    for (const char* p : {"mean_", "sd_", "delta_", "z_"}) out.columns.push_back(p + r);
  for (const auto& c : spec.costs)
    for (const char* p : {"median_", "ratio_"}) out.columns.push_back(p + c);

  for (const auto& [point, groups] : points) {
    const auto ref = reference_of(groups, spec, point_text(spec, point));
    std::vector<Stats> rs(ncol);
    for (std::size_t c = 0; c < ncol; ++c) rs[c] = stats_of(ref->second.values[c]);
    for (auto it = groups.begin(); it != groups.end(); ++it) {
      std::vector<Json> line = point;
      line.push_back(it->first);
      line.push_back(Json(static_cast<std::int64_t>(it->second.rows)));
      line.push_back(Json(static_cast<std::int64_t>(it == ref ? 1 : 0)));
      for (std::size_t c = 0; c < ncol; ++c) {
        const Stats s = stats_of(it->second.values[c]);
        const Stats& r = rs[c];
        const bool have = s.n > 0, have_ref = r.n > 0;
        if (c < kr.size()) {
          if (!have) {
            line.insert(line.end(), 4, Json(nullptr));
            continue;
          }
          line.push_back(number_or_null(s.mean));
          line.push_back(number_or_null(s.sd));
          const double delta = s.mean - r.mean;
          const double se = std::sqrt(s.sd * s.sd / static_cast<double>(s.n) +
                                      (have_ref ? r.sd * r.sd / static_cast<double>(r.n) : 0.0));
          line.push_back(have_ref ? number_or_null(delta) : Json(nullptr));
          line.push_back(have_ref && se > 0 ? number_or_null(delta / se) : Json(nullptr));
        } else {
          line.push_back(have ? number_or_null(s.median) : Json(nullptr));
          line.push_back(have && have_ref && r.median != 0 ? number_or_null(s.median / r.median)
                                                           : Json(nullptr));
        }
      }
      out.rows.push_back(std::move(line));
    }
  }
  return out;
}

}  // namespace dpiflow::store
