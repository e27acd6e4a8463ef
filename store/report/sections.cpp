#include "store/report/sections.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <utility>

namespace dpiflow::store::report {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
// shares start at 0, with room above the highest bin
const char* const kHistogramRange = "set yrange [0:*]\nset offsets 0, 0, graph 0.08, 0\n";

std::string fmt(double x, int digits = 4) {
  if (!std::isfinite(x)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

bool near(double a, double b) {
  return std::abs(a - b) <= 1e-6 * std::max(std::abs(a), std::abs(b));
}

// Rows of a view grouped by task key, the groups ordered by the given numeric columns, then by key.
struct Group {
  std::string key;
  std::vector<std::size_t> rows;
  std::vector<double> order;
};

std::vector<Group> by_key(const ViewData& v, const std::vector<std::string>& order_cols) {
  std::map<std::string, Group> m;
  const int k = v.col("key");
  for (std::size_t i = 0; i < v.rows.size(); ++i) {
    auto& g = m[v.text(i, k)];
    if (g.rows.empty()) {
      g.key = v.text(i, k);
      for (const auto& c : order_cols) g.order.push_back(v.num(i, v.col(c)));
    }
    g.rows.push_back(i);
  }
  std::vector<Group> out;
  for (auto& [key, g] : m) out.push_back(std::move(g));
  std::stable_sort(out.begin(), out.end(), [](const Group& a, const Group& b) {
    for (std::size_t i = 0; i < a.order.size(); ++i) {
      const double x = std::isnan(a.order[i]) ? -1e300 : a.order[i],
                   y = std::isnan(b.order[i]) ? -1e300 : b.order[i];
      if (x != y) return x < y;
    }
    return a.key < b.key;
  });
  return out;
}

// "D 100 um, 110 L/min (40 m/s)" from whichever of the columns a view has.
std::string task_label(const ViewData& v, std::size_t row) {
  std::string out;
  const double d = v.num(row, v.col("carrier_diameter_um"));
  const double q = v.num(row, v.col("flow_rate_l_min"));
  const double u = v.num(row, v.col("inlet_velocity_m_s"));
  if (std::isfinite(d)) out += "D " + fmt(d) + " um";
  if (std::isfinite(q)) out += (out.empty() ? "" : ", ") + fmt(q) + " L/min";
  if (std::isfinite(u))
    out += (out.empty()        ? ""
            : std::isfinite(q) ? " ("
                               : ", ") +
           fmt(u) + " m/s" + (std::isfinite(q) ? ")" : "");
  if (out.empty()) out = "task " + v.text(row, v.col("key")).substr(0, 8);
  return out;
}

// Share of the total weight per bin, as (bin centre, share) rows for `histeps`. log: logarithmic bins.
Block histogram(const std::vector<double>& x, const std::vector<double>& w, double lo, double hi, int bins,
                bool log = false) {
  Block out;
  if (!(hi > lo) || bins <= 0) return out;
  std::vector<double> sum(std::size_t(bins), 0.0);
  double total = 0;
  const double a = log ? std::log10(lo) : lo, b = log ? std::log10(hi) : hi;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || (log && x[i] <= 0)) continue;
    const double t = ((log ? std::log10(x[i]) : x[i]) - a) / (b - a);
    const int bin = std::clamp(int(std::floor(t * bins)), 0, bins - 1);
    const double wi = w.empty() ? 1.0 : w[i];
    sum[std::size_t(bin)] += wi;
    total += wi;
  }
  for (int i = 0; i < bins; ++i) {
    const double c = a + (b - a) * (i + 0.5) / bins;
    out.push_back({log ? std::pow(10.0, c) : c, total > 0 ? sum[std::size_t(i)] / total : 0.0});
  }
  return out;
}

Section make_section(std::string id, std::string title, std::vector<std::string> views) {
  Section s;
  s.id = std::move(id);
  s.title = std::move(title);
  s.views = std::move(views);
  return s;
}

std::string colour(std::size_t i) {
  return " lc " + std::to_string(i % 8 + 1);
}

bool mark_unusable(Section& sec, const ViewData& v, const std::vector<std::string>& needed) {
  if (!v.exists) {
    sec.status = "missing";
    sec.notes.push_back("view " + v.name + " is not in this store (its stage has not run into it)");
    return true;
  }
  if (v.empty()) {
    sec.status = "empty";
    sec.notes.push_back("view " + v.name + " has no rows for this campaign");
    return true;
  }
  std::string lacking;
  for (const auto& c : needed)
    if (v.col(c) < 0) lacking += (lacking.empty() ? "" : ", ") + c;
  if (!lacking.empty()) {
    sec.status = "partial";
    sec.notes.push_back("view " + v.name + " lacks column(s) " + lacking);
    return true;
  }
  return false;
}

// ---- 1. fractions over time in an impact ------------------------------------------------------------------
Section impact_series(SectionContext& ctx) {
  Section sec = make_section("impact-series", "Fractions over time in an impact", {"impact_series"});
  const ViewData& v = ctx.view("impact_series");
  if (mark_unusable(sec, v, {"key", "t_s", "rpf", "dpf", "af"})) return sec;
  auto groups = by_key(v, {"carrier_diameter_um", "velocity_m_s", "angle_deg", "orientation"});
  // the fastest impact closest to normal incidence, lowest orientation
  const int cv = v.col("velocity_m_s"), ca = v.col("angle_deg"), cd = v.col("carrier_diameter_um"),
            co = v.col("orientation");
  const Group* pick = &groups.front();
  auto score = [&](const Group& g) {
    const std::size_t r = g.rows.front();
    return std::make_tuple(std::isfinite(v.num(r, cv)) ? v.num(r, cv) : 0.0,
                           -std::abs((std::isfinite(v.num(r, ca)) ? v.num(r, ca) : 90.0) - 90.0),
                           -(std::isfinite(v.num(r, co)) ? v.num(r, co) : 0.0));
  };
  for (const auto& g : groups)
    if (score(g) > score(*pick)) pick = &g;
  const std::size_t r0 = pick->rows.front();
  std::string what;
  if (std::isfinite(v.num(r0, cd))) what += "D " + fmt(v.num(r0, cd)) + " um, ";
  if (std::isfinite(v.num(r0, cv))) what += fmt(v.num(r0, cv)) + " m/s, ";
  if (std::isfinite(v.num(r0, ca))) what += fmt(v.num(r0, ca)) + " deg, ";
  if (std::isfinite(v.num(r0, co))) what += "orientation " + fmt(v.num(r0, co)) + ", ";
  what += "task " + pick->key.substr(0, 8);

  auto series_of = [&](const Group& g, const char* column) {
    Block b;
    for (std::size_t r : g.rows) b.push_back({v.num(r, v.col("t_s")) * 1e6, v.num(r, v.col(column))});
    std::sort(b.begin(), b.end());
    return b;
  };
  PlotSpec p;
  p.title = "Drug fractions during one impact (" + what + ")";
  p.xlabel = "time since impact start [us]";
  p.ylabel = "fraction of loaded drug [-]";
  p.setup = "set yrange [0:1]";
  p.series = {{"airborne (AF)", series_of(*pick, "af"), "lines lw 2" + colour(0)},
              {"on carrier (RPF)", series_of(*pick, "rpf"), "lines lw 2" + colour(1)},
              {"on wall (DPF)", series_of(*pick, "dpf"), "lines lw 2" + colour(2)}};
  sec.plots.push_back(render(*ctx.gnuplot, p,
                             "campaign " + ctx.campaign + "; " + std::to_string(pick->rows.size()) +
                                 " samples of 1 impact; " + std::to_string(groups.size()) +
                                 " impacts in the view"));

  // airborne fraction against time for every velocity at the same diameter, angle and orientation
  PlotSpec q;
  q.title = "Airborne fraction against time, by impact velocity";
  q.xlabel = p.xlabel;
  q.ylabel = "airborne fraction AF [-]";
  std::size_t n = 0, samples = 0;
  for (const auto& g : groups) {
    const std::size_t r = g.rows.front();
    auto same = [&](int c) {
      const double a = v.num(r, c), b = v.num(r0, c);
      return (std::isnan(a) && std::isnan(b)) || near(a, b);
    };
    if (!same(cd) || !same(ca) || !same(co)) continue;
    if (n == 10) break;
    q.series.push_back({fmt(v.num(r, cv)) + " m/s", series_of(g, "af"), "lines lw 2" + colour(n)});
    samples += g.rows.size();
    ++n;
  }
  std::string at;
  if (std::isfinite(v.num(r0, cd))) at += "D " + fmt(v.num(r0, cd)) + " um, ";
  if (std::isfinite(v.num(r0, ca))) at += fmt(v.num(r0, ca)) + " deg";
  sec.plots.push_back(render(*ctx.gnuplot, q,
                             "campaign " + ctx.campaign + "; " + at + "; " + std::to_string(n) +
                                 " impacts, " + std::to_string(samples) + " samples"));
  return sec;
}

// ---- 2. fragment size distribution ------------------------------------------------------------------------
Section fragments(SectionContext& ctx) {
  Section sec = make_section("fragments", "Fragment size distribution", {"fragment"});
  const ViewData& v = ctx.view("fragment");
  if (mark_unusable(sec, v, {"key", "n"})) return sec;
  const bool aero = v.col("d_a_um") >= 0;
  const int cdia = aero ? v.col("d_a_um") : v.col("d_v_um");
  if (cdia < 0) {
    sec.status = "partial";
    sec.notes.push_back("view fragment lacks d_a_um and d_v_um");
    return sec;
  }
  double lo = 1e300, hi = 0, total = 0, fine = 0;
  for (std::size_t i = 0; i < v.rows.size(); ++i) {
    const double d = v.num(i, cdia), n = v.num(i, v.col("n"));
    if (!(d > 0) || !std::isfinite(n)) continue;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    total += n;
    if (d < 5.0) fine += n;
  }
  if (!(hi > 0)) {
    sec.status = "empty";
    sec.notes.push_back("no fragment with a positive diameter");
    return sec;
  }
  if (!(hi > lo)) hi = lo * 1.1, lo = lo / 1.1;
  const int cd = v.col("carrier_diameter_um");
  std::map<double, std::pair<std::vector<double>, std::vector<double>>> by_d;
  std::map<double, std::set<std::string>> impacts;
  for (std::size_t i = 0; i < v.rows.size(); ++i) {
    const double d = cd >= 0 ? v.num(i, cd) : kNaN;
    const double key = std::isfinite(d) ? d : -1;
    by_d[key].first.push_back(v.num(i, cdia));
    by_d[key].second.push_back(v.num(i, v.col("n")));
    impacts[key].insert(v.text(i, v.col("key")));
  }
  PlotSpec p;
  p.title =
      "Drug by fragment size (" + std::string(aero ? "aerodynamic" : "volume-equivalent") + " diameter)";
  p.xlabel =
      std::string(aero ? "fragment aerodynamic diameter d_a" : "fragment volume-equivalent diameter d_v") +
      " [um]";
  p.ylabel = "share of the airborne drug per bin [-]";
  p.logx = true;
  p.setup =
      std::string(kHistogramRange) +
      "set arrow from 5, graph 0 to 5, graph 1 nohead dt 2\nset label 'fine < 5 um' at 5, graph 0.95 right "
      "offset -1,0";
  std::size_t i = 0, n_impacts = 0;
  for (auto& [d, xw] : by_d) {
    p.series.push_back({d > 0 ? "D " + fmt(d) + " um (" + std::to_string(impacts[d].size()) + " impacts)"
                              : std::to_string(impacts[d].size()) + " impacts",
                        histogram(xw.first, xw.second, lo, hi * 1.0001, 24, true),
                        "histeps lw 2" + colour(i++)});
    n_impacts += impacts[d].size();
  }
  sec.notes.push_back("share of the fragments' drug below 5 um: " + fmt(total > 0 ? fine / total : kNaN) +
                      " (" + fmt(fine, 8) + " of " + fmt(total, 8) + " drug particles)");
  sec.plots.push_back(render(*ctx.gnuplot, p,
                             "campaign " + ctx.campaign + "; " + std::to_string(v.rows.size()) +
                                 " fragments of " + std::to_string(n_impacts) +
                                 " impacts, weighted by drug particles"));
  return sec;
}

// ---- 3. fractions against velocity and angle, with the fitted surfaces ------------------------------------

// The fitted surface of `response` as a map over (v, theta) with contour lines every 0.1 (the paper's Fig.
// 7), and the measured means labelled at their points. `expr` is the gnuplot form of the raw fit in VV, TT,
// DD.
PlotSpec contour_map(const std::string& response, double d, const std::string& expr, double dd,
                     std::pair<double, double> v, std::pair<double, double> theta,
                     const std::map<double, std::map<double, std::vector<double>>>& pts) {
  PlotSpec m;
  m.command = "splot";
  m.title = std::string(response) + " over impact velocity and angle: fitted surface" +
            (std::isfinite(d) ? " (D " + fmt(d) + " um)" : "");
  m.xlabel = "impact velocity v [m/s]";
  m.ylabel = "impact angle theta [deg] (90 = normal)";
  m.setup = "fit_f(VV, TT, DD) = " + expr +
            "\nset view map\nset pm3d map\nset contour base\nset cntrparam levels incremental 0, 0.1, 1\n"
            "set cntrlabel onecolor\nset style textbox opaque noborder\n"
            "set palette defined (0 '#ffffe5', 0.4 '#fee391', 0.7 '#fe9929', 1 '#cc4c02')\n"
            "set isosamples 31, 31\nset samples 31, 31\nset cbrange [0:1]\n"
            "set cblabel '" +
            response + " [-]'\nunset key\nset xrange [" + fmt(v.first, 17) + ":" + fmt(v.second, 17) +
            "]\nset yrange [" + fmt(theta.first, 17) + ":" + fmt(theta.second, 17) + "]\n";
  m.functions.push_back("fit_f(x, y, " + fmt(dd, 17) + ") with pm3d nocontour notitle");
  m.functions.push_back("fit_f(x, y, " + fmt(dd, 17) + ") with lines nosurface lc rgb '#555555' notitle");
  Block b;
  for (const auto& [angle, by_v] : pts)
    for (const auto& [vel, ys] : by_v) {
      double s = 0;
      for (double y : ys) s += y;
      b.push_back({vel, angle, s / double(ys.size())});
    }
  m.series.push_back({"mean of the impacts", b,
                      "labels nocontour point pt 7 ps 0.6 lc rgb '#000000' offset 0, 0.6 font ',9' boxed",
                      "1:2:(0):(sprintf('%.2f', $3))"});
  return m;
}

// Per angle, (v, used) of the surface task `key` and `response` from the view surface_grid (empty when the
// view or the task's rows are missing: surface tasks before stage version 2 did not write it).
std::vector<Block> used_lines(const ViewData& g, const std::string& key, const std::string& response,
                              const std::vector<double>& angles) {
  if (!g.exists || !g.has({"key", "response", "velocity_m_s", "angle_deg", "used"})) return {};
  std::vector<Block> out(angles.size());
  bool any = false;
  const int ck = g.col("key"), cr = g.col("response"), cv = g.col("velocity_m_s"), ca = g.col("angle_deg"),
            cu = g.col("used");
  for (std::size_t i = 0; i < g.rows.size(); ++i) {
    if (g.text(i, ck) != key || g.text(i, cr) != response) continue;
    const double y = g.num(i, cu);
    if (!std::isfinite(y)) continue;
    for (std::size_t a = 0; a < angles.size(); ++a)
      if (near(g.num(i, ca), angles[a])) {
        out[a].push_back({g.num(i, cv), y});
        any = true;
      }
  }
  if (!any) return {};
  for (auto& b : out) std::sort(b.begin(), b.end());
  return out;
}

Section surfaces(SectionContext& ctx) {
  Section sec =
      make_section("surfaces", "FPF, RPF and DPF against impact velocity and angle, with the fitted surfaces",
                   {"impact", "surface", "surface_coef", "surface_grid"});
  const ViewData& im = ctx.view("impact");
  if (mark_unusable(sec, im, {"key", "velocity_m_s", "angle_deg"})) return sec;
  const ViewData& sf = ctx.view("surface");
  const ViewData& co = ctx.view("surface_coef");
  const bool have_fits = sf.exists && co.exists && !sf.empty() &&
                         sf.has({"key", "response", "model", "carrier_diameter_um"}) &&
                         co.has({"key", "response", "name", "value"});
  if (!have_fits) {
    sec.status = "partial";
    sec.notes.push_back(
        "no fitted surfaces for this campaign (views surface, surface_coef missing or empty): "
        "data points only");
  }
  const int cd = im.col("carrier_diameter_um"), cv = im.col("velocity_m_s"), ca = im.col("angle_deg");
  std::set<double> diameters;
  for (std::size_t i = 0; i < im.rows.size(); ++i) diameters.insert(cd >= 0 ? im.num(i, cd) : kNaN);
  for (const char* response : {"fpf_loaded", "rpf_loaded", "dpf_loaded"}) {
    const int cr = im.col(response);
    if (cr < 0) {
      sec.notes.push_back(std::string("view impact has no column ") + response);
      continue;
    }
    for (double d : diameters) {
      // points: mean and range over the replicates (orientations) at each (v, theta)
      std::map<double, std::map<double, std::vector<double>>> pts;  // angle -> v -> values
      std::size_t n = 0;
      for (std::size_t i = 0; i < im.rows.size(); ++i) {
        const double di = cd >= 0 ? im.num(i, cd) : kNaN;
        if (!(std::isnan(d) && std::isnan(di)) && !near(d, di)) continue;
        const double y = im.num(i, cr);
        if (!std::isfinite(y)) continue;
        pts[im.num(i, ca)][im.num(i, cv)].push_back(y);
        ++n;
      }
      if (n == 0) continue;
      PlotSpec p;
      p.title = std::string(response) + " against impact velocity, one colour per angle" +
                (std::isfinite(d) ? " (D " + fmt(d) + " um)" : "");
      p.xlabel = "impact velocity v [m/s]";
      p.ylabel = std::string(response) + " [-] (fraction of loaded drug)";
      std::size_t k = 0, n_points = 0;
      std::vector<double> angles;
      double vmax = 0;
      for (auto& [angle, by_v] : pts) {
        Block b;
        for (auto& [vel, ys] : by_v) {
          double s = 0;
          for (double y : ys) s += y;
          b.push_back({vel, s / double(ys.size()), *std::min_element(ys.begin(), ys.end()),
                       *std::max_element(ys.begin(), ys.end())});
          vmax = std::max(vmax, vel);
          ++n_points;
        }
        p.series.push_back({fmt(angle) + " deg", b, "yerrorbars pt 7 ps 0.8" + colour(k)});
        angles.push_back(angle);
        ++k;
      }
      std::string fit_note = "no fitted surface";
      bool have_used = false;
      std::optional<PlotSpec> map;  // the fitted surface as a contour map, when it can be drawn
      if (have_fits) {
        std::size_t srow = sf.rows.size();
        for (std::size_t i = 0; i < sf.rows.size(); ++i)
          if (sf.text(i, sf.col("response")) == response &&
              (near(sf.num(i, sf.col("carrier_diameter_um")), d) || (diameters.size() == 1)))
            srow = i;
        if (srow < sf.rows.size()) {
          const std::string key = sf.text(srow, sf.col("key"));
          std::map<std::string, double> coef;
          for (std::size_t i = 0; i < co.rows.size(); ++i)
            if (co.text(i, co.col("key")) == key && co.text(i, co.col("response")) == response)
              coef[co.text(i, co.col("name"))] = co.num(i, co.col("value"));
          std::map<std::string, std::string> vars = {
              {"v", "velocity_m_s"}, {"theta", "angle_deg"}, {"D", "carrier_diameter_um"}};
          if (ctx.db) {
            const auto res = ctx.db->select(
                "SELECT json_extract(result, '$.variables') FROM result WHERE key = ?1", {key});
            if (!res.empty() && res[0][0].is_string()) {
              const Json j = Json::parse(res[0][0].get<std::string>(), nullptr, false);
              if (j.is_object()) {
                vars.clear();
                for (auto& [name, column] : j.items())
                  if (column.is_string()) vars[name] = column.get<std::string>();
              }
            }
          }
          std::string why;
          const std::string expr = model_to_gnuplot(sf.text(srow, sf.col("model")), coef, vars, &why);
          if (expr.empty()) {
            // The raw model cannot be written for gnuplot, but the grid of the join's values needs no model.
            const auto used = used_lines(ctx.view("surface_grid"), key, response, angles);
            for (std::size_t a = 0; a < used.size(); ++a)
              if (!used[a].empty()) p.series.push_back({"", used[a], "lines lw 2" + colour(a)});
            have_used = !used.empty();
            fit_note =
                have_used
                    ? "lines: the surface as the join evaluates it (the raw fit is not drawn: " + why + ")"
                    : "fitted surface not drawn: " + why;
          } else {
            double vlo = sf.num(srow, sf.col("v_min_m_s")), vhi = sf.num(srow, sf.col("v_max_m_s"));
            if (!std::isfinite(vlo)) vlo = 0;
            if (!std::isfinite(vhi)) vhi = vmax;
            p.setup += "fit_f(VV, TT, DD) = " + expr + "\n";
            const double dd = std::isfinite(d) ? d : sf.num(srow, sf.col("carrier_diameter_um"));
            // Solid: the surface as the join evaluates it (view surface_grid: threshold, ramp, clamp and
            // projection), when the surface task wrote it; dashed: the raw fit over its domain.
            const auto used = used_lines(ctx.view("surface_grid"), key, response, angles);
            for (std::size_t a = 0; a < angles.size(); ++a) {
              if (!used.empty() && !used[a].empty())
                p.series.push_back({"", used[a], "lines lw 2" + colour(a)});  // title "": no key entry
              p.functions.push_back("(x < " + fmt(vlo, 17) + " || x > " + fmt(vhi, 17) +
                                    ") ? 1/0 : fit_f(x, " + fmt(angles[a], 17) + ", " + fmt(dd, 17) +
                                    ") with lines " + (used.empty() ? "lw 2" : "dt 2 lw 1") + colour(a) +
                                    " notitle");
            }
            have_used = !used.empty();
            double tlo = sf.has({"theta_min_deg"}) ? sf.num(srow, sf.col("theta_min_deg")) : kNaN;
            double thi = sf.has({"theta_max_deg"}) ? sf.num(srow, sf.col("theta_max_deg")) : kNaN;
            if (!std::isfinite(tlo)) tlo = angles.front();
            if (!std::isfinite(thi)) thi = angles.back();
            if (vhi > vlo && thi > tlo)  // a map needs a domain in both variables
              map = contour_map(response, d, expr, dd, {vlo, vhi}, {tlo, thi}, pts);
            fit_note = "lines: fitted surface " + sf.text(srow, sf.col("model")) +
                       (have_used ? ", solid as the join evaluates it (threshold, clamp to the domain, "
                                    "consistency projection), dashed the raw fit over its velocity domain "
                                  : " (raw fit, before the consistency projection: this surface task wrote "
                                    "no surface_grid) over its velocity domain ") +
                       fmt(vlo) + ".." + fmt(vhi) + " m/s";
          }
        }
      }
      p.setup += "set xrange [0:" + fmt(vmax * 1.05, 6) + "]\n";
      sec.notes.push_back(std::string(response) + (std::isfinite(d) ? ", D " + fmt(d) + " um" : "") + ": " +
                          fit_note);
      const bool drawn = fit_note.rfind("lines:", 0) == 0;
      sec.plots.push_back(
          render(*ctx.gnuplot, p,
                 "campaign " + ctx.campaign + "; " + std::to_string(n) + " impacts at " +
                     std::to_string(n_points) + " (v, theta) points, mean and range over replicates" +
                     (drawn ? (have_used ? "; solid lines: surface as used by Eq. 6, dashed: raw fit"
                                         : "; lines: fitted surface (raw fit)")
                            : "; no fitted surface drawn")));
      if (map)
        sec.plots.push_back(render(*ctx.gnuplot, *map,
                                   "campaign " + ctx.campaign +
                                       "; fitted surface (raw fit), contours every 0.1; labels: "
                                       "means of " +
                                       std::to_string(n) + " impacts at " + std::to_string(n_points) +
                                       " (v, theta) points"));
    }
  }
  return sec;
}

// ---- 4. impact velocity and angle distributions, impacts per carrier --------------------------------------
Section collisions(SectionContext& ctx) {
  Section sec = make_section("collisions",
                             "Impact velocity and angle distributions, impacts per carrier, per flow rate",
                             {"collision", "carrier_exit"});
  const ViewData& v = ctx.view("collision");
  if (mark_unusable(sec, v, {"key", "carrier", "impact_velocity_m_s", "impact_angle_deg"})) return sec;
  const int cp = v.col("partner");
  auto groups = by_key(v, {"carrier_diameter_um", "flow_rate_l_min", "inlet_velocity_m_s"});
  double vmax = 0;
  for (std::size_t i = 0; i < v.rows.size(); ++i)
    vmax = std::max(vmax, v.num(i, v.col("impact_velocity_m_s")));
  const ViewData& ex = ctx.view("carrier_exit");
  PlotSpec pv, pa, pn;
  pv.title = "Carrier-wall impact velocity distribution";
  pv.xlabel = "impact velocity [m/s]";
  pv.ylabel = "share of impacts per bin [-]";
  pa.title = "Carrier-wall impact angle distribution (90 deg = normal)";
  pa.xlabel = "impact angle [deg]";
  pa.ylabel = pv.ylabel;
  pa.setup = "set xrange [0:90]\n" + std::string(kHistogramRange);
  pv.setup = kHistogramRange;
  pn.setup = kHistogramRange;
  pn.title = "Carrier-wall impacts per carrier";
  pn.xlabel = "impacts per carrier";
  pn.ylabel = "share of carriers [-]";
  std::size_t total = 0, k = 0;
  for (const auto& g : groups) {
    std::vector<double> vel, ang;
    std::map<std::string, double> per_carrier;
    for (std::size_t r : g.rows) {
      if (cp >= 0 && v.text(r, cp) != "wall") continue;
      vel.push_back(v.num(r, v.col("impact_velocity_m_s")));
      ang.push_back(v.num(r, v.col("impact_angle_deg")));
      per_carrier[v.text(r, v.col("carrier"))] += 1;
    }
    if (ex.exists && ex.col("carrier") >= 0 && ex.col("key") >= 0)
      for (std::size_t i = 0; i < ex.rows.size(); ++i)
        if (ex.text(i, ex.col("key")) == g.key) per_carrier.emplace(ex.text(i, ex.col("carrier")), 0.0);
    const std::string label = task_label(v, g.rows.front());
    pv.series.push_back({label + " (" + std::to_string(vel.size()) + ")",
                         histogram(vel, {}, 0, vmax * 1.0001, 30), "histeps lw 2" + colour(k)});
    pa.series.push_back({label + " (" + std::to_string(ang.size()) + ")", histogram(ang, {}, 0, 90.0001, 18),
                         "histeps lw 2" + colour(k)});
    std::vector<double> counts;
    double sum = 0, mx = 0;
    for (auto& [c, n] : per_carrier) {
      counts.push_back(n);
      sum += n;
      mx = std::max(mx, n);
    }
    Block b;
    for (int n = 0; n <= int(mx); ++n) {
      double share = 0;
      for (double c : counts) share += c == n ? 1 : 0;
      b.push_back({double(n), counts.empty() ? 0 : share / double(counts.size())});
    }
    pn.series.push_back({label + " (" + std::to_string(counts.size()) + " carriers)", b,
                         "linespoints lw 2 pt 7" + colour(k)});
    sec.notes.push_back(label + ": " + std::to_string(vel.size()) + " carrier-wall impacts of " +
                        std::to_string(counts.size()) + " carriers, " +
                        fmt(counts.empty() ? kNaN : sum / double(counts.size())) + " per carrier");
    total += vel.size();
    ++k;
  }
  const std::string cap = "campaign " + ctx.campaign + "; " + std::to_string(total) +
                          " carrier-wall impacts in " + std::to_string(groups.size()) +
                          " inhaler runs (counts in the legend)";
  sec.plots.push_back(render(*ctx.gnuplot, pv, cap));
  sec.plots.push_back(render(*ctx.gnuplot, pa, cap));
  sec.plots.push_back(render(*ctx.gnuplot, pn, cap));
  return sec;
}

// ---- 5. carrier-wall against carrier-carrier collision energy over time -----------------------------------
Section energy(SectionContext& ctx) {
  Section sec = make_section("energy", "Carrier-wall against carrier-carrier collision energy over time",
                             {"collision"});
  const ViewData& v = ctx.view("collision");
  if (mark_unusable(sec, v, {"key", "t_s", "energy_j", "partner"})) return sec;
  auto groups = by_key(v, {"carrier_diameter_um", "flow_rate_l_min", "inlet_velocity_m_s"});
  std::size_t shown = 0;
  for (const auto& g : groups) {
    if (shown == 12) {
      sec.notes.push_back("only the first 12 inhaler runs are plotted");
      break;
    }
    std::vector<std::pair<double, double>> wall, carrier;
    for (std::size_t r : g.rows) {
      const auto pair = std::make_pair(v.num(r, v.col("t_s")), v.num(r, v.col("energy_j")));
      (v.text(r, v.col("partner")) == "wall" ? wall : carrier).push_back(pair);
    }
    auto cumulative = [](std::vector<std::pair<double, double>>& e) {
      std::sort(e.begin(), e.end());
      Block b;
      double s = 0;
      for (auto& [t, j] : e) {
        if (std::isfinite(j)) s += j;
        b.push_back({t, s});
      }
      return b;
    };
    PlotSpec p;
    const std::string label = task_label(v, g.rows.front());
    p.title = "Cumulative collision energy, " + label;
    p.xlabel = "time [s]";
    p.ylabel = "cumulative collision energy [J]";
    p.setup = "set format y '%.2g'";
    const std::size_t nw = wall.size(), nc = carrier.size();
    p.series = {
        {"carrier-wall (" + std::to_string(nw) + ")", cumulative(wall), "steps lw 2" + colour(0)},
        {"carrier-carrier (" + std::to_string(nc) + ")", cumulative(carrier), "steps lw 2" + colour(1)}};
    sec.plots.push_back(render(*ctx.gnuplot, p,
                               "campaign " + ctx.campaign + "; " + std::to_string(nw) + " carrier-wall and " +
                                   std::to_string(nc) + " carrier-carrier collisions"));
    ++shown;
  }
  return sec;
}

// ---- 6 and 7. dispersion ----------------------------------------------------------------------------------
struct Disp {
  double d, q, u, fpf, lo, hi, fpe;
  std::int64_t carriers;
};

std::vector<Disp> dispersion_rows(const ViewData& v) {
  std::vector<Disp> out;
  for (std::size_t i = 0; i < v.rows.size(); ++i) {
    Disp x{
        v.num(i, v.col("carrier_diameter_um")), v.num(i, v.col("flow_rate_l_min")),
        v.num(i, v.col("inlet_velocity_m_s")),  v.num(i, v.col("fpf_loaded")),
        v.num(i, v.col("fpf_loaded_lo")),       v.num(i, v.col("fpf_loaded_hi")),
        v.num(i, v.col("fpf_emitted")),         std::int64_t(std::max(0.0, v.num(i, v.col("n_carriers"))))};
    if (!std::isfinite(x.lo)) x.lo = x.fpf;
    if (!std::isfinite(x.hi)) x.hi = x.fpf;
    out.push_back(x);
  }
  return out;
}

Section fpf_size_flow(SectionContext& ctx) {
  Section sec =
      make_section("fpf-size-flow", "FPF_loaded against carrier size and flow rate", {"dispersion"});
  const ViewData& v = ctx.view("dispersion");
  if (mark_unusable(sec, v, {"carrier_diameter_um", "fpf_loaded"})) return sec;
  const auto rows = dispersion_rows(v);
  std::int64_t carriers = 0;
  for (const auto& r : rows) carriers += r.carriers;
  // flow label: L/min if known, else inlet velocity
  auto flow_of = [](const Disp& r) { return std::isfinite(r.q) ? r.q : r.u; };
  const bool by_q = std::all_of(rows.begin(), rows.end(), [](const Disp& r) { return std::isfinite(r.q); });
  const std::string flow_unit = by_q ? " L/min" : " m/s inlet";
  std::map<double, Block> per_flow, per_size;
  for (const auto& r : rows) {
    per_flow[std::round(flow_of(r) * 1e6) / 1e6].push_back({r.d, r.fpf, r.lo, r.hi});
    per_size[std::round(r.d * 1e6) / 1e6].push_back({flow_of(r), r.fpf, r.lo, r.hi});
  }
  PlotSpec a, b;
  a.title = "FPF_loaded against carrier diameter, one line per flow rate";
  a.xlabel = "carrier diameter [um]";
  a.ylabel = "FPF_loaded [-] (fine drug / loaded drug)";
  b.title = "FPF_loaded against flow rate, one line per carrier diameter";
  b.xlabel = by_q ? "flow rate [L/min]" : "inlet velocity [m/s]";
  b.ylabel = a.ylabel;
  std::size_t k = 0;
  for (auto& [q, blk] : per_flow) {
    std::sort(blk.begin(), blk.end());
    a.series.push_back(
        {std::isfinite(q) ? fmt(q) + flow_unit : "flow unknown", blk, "yerrorlines lw 2 pt 7" + colour(k++)});
  }
  k = 0;
  for (auto& [d, blk] : per_size) {
    std::sort(blk.begin(), blk.end());
    b.series.push_back({"D " + fmt(d) + " um", blk, "yerrorlines lw 2 pt 7" + colour(k++)});
  }
  const std::string cap = "campaign " + ctx.campaign + "; " + std::to_string(rows.size()) +
                          " dispersion tasks, " + std::to_string(carriers) +
                          " carriers; bars: bootstrap interval";
  sec.plots.push_back(render(*ctx.gnuplot, a, cap));
  sec.plots.push_back(render(*ctx.gnuplot, b, cap));
  return sec;
}

Section fpf_emitted(SectionContext& ctx) {
  Section sec = make_section("fpf-emitted", "FPF_emitted against FPF_loaded", {"dispersion"});
  const ViewData& v = ctx.view("dispersion");
  if (mark_unusable(sec, v, {"carrier_diameter_um", "fpf_loaded", "fpf_emitted"})) return sec;
  const auto rows = dispersion_rows(v);
  std::map<double, Block> per_size;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  int n = 0;
  for (const auto& r : rows) {
    if (!std::isfinite(r.fpf) || !std::isfinite(r.fpe)) continue;
    per_size[std::round(r.d * 1e6) / 1e6].push_back({r.fpf, r.fpe});
    sx += r.fpf;
    sy += r.fpe;
    sxx += r.fpf * r.fpf;
    sxy += r.fpf * r.fpe;
    syy += r.fpe * r.fpe;
    ++n;
  }
  PlotSpec p;
  p.title = "FPF_emitted against FPF_loaded";
  p.xlabel = "FPF_loaded [-] (fine / loaded)";
  p.ylabel = "FPF_emitted [-] (fine / emitted)";
  std::size_t k = 0;
  for (auto& [d, blk] : per_size)
    p.series.push_back({"D " + fmt(d) + " um", blk, "points pt 7 ps 1.2" + colour(k++)});
  // Two points always lie on a line (R^2 1): the paper's claim that FPF_emitted is linear in FPF_loaded needs
  // three or more to be tested at all.
  std::string fit = "fewer than 3 points: no line fitted (a line through 2 points tests nothing)";
  const double det = n * sxx - sx * sx;
  if (n >= 3 && det > 1e-300) {
    const double slope = (n * sxy - sx * sy) / det, icpt = (sy - slope * sx) / n;
    const double ss_tot = syy - sy * sy / n;
    double ss_res = 0;
    for (const auto& r : rows)
      if (std::isfinite(r.fpf) && std::isfinite(r.fpe)) ss_res += std::pow(r.fpe - (icpt + slope * r.fpf), 2);
    const double r2 = ss_tot > 0 ? 1 - ss_res / ss_tot : kNaN;
    p.functions.push_back(fmt(icpt, 17) + " + " + fmt(slope, 17) +
                          "*x with lines dt 2 lc rgb 'black' title " + gp_quote("least squares"));
    fit = "least-squares line FPF_emitted = " + fmt(icpt) + " + " + fmt(slope) + " FPF_loaded (R^2 " +
          fmt(r2) + ", n " + std::to_string(n) + ")";
  }
  sec.notes.push_back(fit);
  sec.plots.push_back(render(
      *ctx.gnuplot, p, "campaign " + ctx.campaign + "; " + std::to_string(n) + " dispersion tasks; " + fit));
  return sec;
}

}  // namespace

const ViewData& SectionContext::view(const std::string& name) const {
  auto it = views.find(name);
  if (it != views.end()) return it->second;
  static std::map<std::string, ViewData> missing;  // a named, non-existent view
  auto& m = missing[name];
  m.name = name;
  return m;
}

std::vector<Section> build_sections(SectionContext& ctx) {
  return {impact_series(ctx), fragments(ctx),     surfaces(ctx),   collisions(ctx),
          energy(ctx),        fpf_size_flow(ctx), fpf_emitted(ctx)};
}

std::string model_to_gnuplot(const std::string& model, const std::map<std::string, double>& coefficients,
                             const std::map<std::string, std::string>& variable_columns, std::string* why) {
  static const std::map<std::string, std::string> roles = {
      {"velocity_m_s", "VV"}, {"angle_deg", "TT"}, {"carrier_diameter_um", "DD"}};
  static const std::map<std::string, std::string> functions = {{"exp", "exp"},
                                                               {"log", "log"},
                                                               {"sqrt", "sqrt"},
                                                               {"logistic", "1.0/(1.0+exp(-1.0*"},
                                                               {"inv_logit", "1.0/(1.0+exp(-1.0*"}};
  std::string out;
  std::vector<int> closing;  // extra ')' to add when a logistic call's parenthesis closes
  int depth = 0;
  bool after_pow = false, pending_logistic = false;
  for (std::size_t i = 0; i < model.size();) {
    const char c = model[i];
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t j = i;
      while (j < model.size() && (std::isalnum(static_cast<unsigned char>(model[j])) || model[j] == '_')) ++j;
      const std::string id = model.substr(i, j - i);
      i = j;
      auto f = functions.find(id);
      if (f != functions.end()) {
        out += f->second;
        pending_logistic = f->second.rfind("1.0/", 0) == 0;
      } else if (auto v = variable_columns.find(id); v != variable_columns.end()) {
        auto r = roles.find(v->second);
        if (r == roles.end()) {
          if (why) *why = "variable " + id + " is column " + v->second + ", which the report cannot vary";
          return "";
        }
        out += r->second;
      } else if (auto k = coefficients.find(id); k != coefficients.end()) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "(%.17g)", k->second);
        out += buf;
      } else {
        if (why) *why = "no value for coefficient " + id;
        return "";
      }
      after_pow = false;
      continue;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      std::size_t j = i;
      bool real = false;
      while (j < model.size() && (std::isdigit(static_cast<unsigned char>(model[j])) || model[j] == '.')) {
        real |= model[j] == '.';
        ++j;
      }
      if (j < model.size() && (model[j] == 'e' || model[j] == 'E')) {
        real = true;
        ++j;
        if (j < model.size() && (model[j] == '+' || model[j] == '-')) ++j;
        while (j < model.size() && std::isdigit(static_cast<unsigned char>(model[j]))) ++j;
      }
      out += model.substr(i, j - i);
      if (!real && !after_pow) out += ".0";
      i = j;
      after_pow = false;
      continue;
    }
    if (c == '^') {
      out += "**";
      after_pow = true;
      ++i;
      continue;
    }
    if (c == '(') {
      ++depth;
      closing.push_back(pending_logistic ? 2 : 0);
      pending_logistic = false;
      out += '(';
    } else if (c == ')') {
      --depth;
      if (closing.empty()) {
        if (why) *why = "unbalanced parentheses";
        return "";
      }
      out += ')';
      out += std::string(std::size_t(closing.back()), ')');
      closing.pop_back();
    } else if (std::string("+-*/").find(c) != std::string::npos) {
      out += c;
      if (c != '-') after_pow = false;  // keep "^-2" an integer exponent
    } else {
      if (why) *why = std::string("unexpected character '") + c + "'";
      return "";
    }
    ++i;
  }
  if (depth != 0) {
    if (why) *why = "unbalanced parentheses";
    return "";
  }
  return out;
}

}  // namespace dpiflow::store::report
