#include "stages/impact/explain.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "stages/dem/effects/drag.hpp"
#include "stages/dem/effects/vdw.hpp"
#include "stages/dem/timestep.hpp"
#include "stages/impact/impact_model.hpp"
#include "stages/impact/impact_params.hpp"

namespace dpiflow::impact {
namespace {

std::string g(double v) {
  std::ostringstream o;
  o.precision(3);
  o << v;
  return o.str();
}

bool has(const std::vector<std::string>& e, const std::string& k) {
  return std::find(e.begin(), e.end(), k) != e.end();
}

// The numbers of one small particle (diameter d, density rho) adhering to a partner of radius r2 (0 = plane).
struct Numbers {
  double weight, f_vdw, bond, re, stokes_time, drag, drag_over_vdw, cunningham;
};
Numbers numbers(double d, double rho, double hamaker, double r2, double h_min, double slip, double rho_f,
                double mu_f) {
  Numbers n{};
  const double r = 0.5 * d, m = rho * std::numbers::pi * d * d * d / 6;
  n.weight = m * 9.81;
  n.f_vdw = hamaker > 0 ? (r2 > 0 ? dem::effects::vdw_sphere_sphere(hamaker, r, r2, h_min)
                                  : dem::effects::vdw_sphere_plane(hamaker, r, h_min))
                        : 0;
  n.bond = n.f_vdw / n.weight;
  n.re = rho_f * d * slip / mu_f;
  n.stokes_time = rho * d * d / (18 * mu_f);
  n.drag = slip > 0 ? 0.5 * dem::drag_coefficient(dem::DragModel::DiFelice, n.re) * rho_f * std::numbers::pi *
                          d * d / 4 * slip * slip
                    : 0;
  n.drag_over_vdw = n.f_vdw > 0 ? n.drag / n.f_vdw : INFINITY;
  n.cunningham = dem::cunningham_factor(d, 0.068e-6);
  return n;
}

}  // namespace

std::vector<ExplainLine> explain_impact_params(const Json& p) {
  const ImpactConfig c = impact_config(p);
  const auto& cc = c.coating;
  const double rho_f = 1.205, mu_f = 1.81e-5;
  const double hdc = std::sqrt(cc.drug.hamaker * cc.carrier.hamaker);
  // the air speed a drug on the carrier sees once the carrier is at the wall: its top, in a linear layer
  const bool layer = c.flow == "linear_shear";
  const double slip =
      layer ? c.shear_velocity * std::min(1.0, (cc.carrier.diameter + cc.drug.diameter) / c.shear_layer)
            : c.shear_velocity;
  const double shear_rate = layer ? c.shear_velocity / c.shear_layer : c.shear_velocity / 1e-3;
  const Numbers n =
      numbers(cc.drug.diameter, cc.drug.density, hdc, 0.5 * cc.carrier.diameter, cc.h_min, slip, rho_f, mu_f);
  // inertial pull at the peak Hertz deceleration of the carrier on the wall
  const double rc = 0.5 * cc.carrier.diameter;
  const double mc = cc.carrier.density * 4.0 / 3.0 * std::numbers::pi * rc * rc * rc;
  const double md = cc.drug.density * std::numbers::pi * std::pow(cc.drug.diameter, 3) / 6;
  dem::Material a = to_material(cc.carrier, "c"), b = to_material(c.wall, "w");
  const auto pw = dem::MaterialTable::combine(a, b);
  const double vn = c.velocity * std::sin(c.angle);
  const auto hz = dem::hertz_impact(pw.e_star, rc, mc, vn);
  const double pull = md * hz.max_force / mc;
  const double window = c.end_window;
  std::vector<ExplainLine> L;
  const auto& e = c.effects;
  auto add = [&](std::string name, std::string flag_if_on, std::string flag_if_off, std::string nums) {
    const bool on = has(e, name);
    L.push_back({name, on, on ? flag_if_on : flag_if_off, std::move(nums)});
  };
  const bool adhesion_matters = n.bond > 10 || pull < 100 * n.f_vdw;
  add("hertz", "", has(e, "jkr") ? "" : "omitted but would matter", "normal contact: the impact itself");
  add("jkr", "", "", "alternative adhesive contact law");
  add("damping", "", "omitted but would matter",
      "restitution from c_n = " + g(cc.carrier.damping) + "; without it every contact is elastic");
  add("mindlin", "", "omitted but would matter",
      "oblique impact at " + g(c.angle * 180 / std::numbers::pi) + " deg: tangential load on every contact");
  add("rolling", "", "", "rolling resistance mu_r' = " + g(cc.drug.rolling) + " of R*");
  add("vdw", has(e, "jkr") ? "included but cannot matter (jkr already carries the adhesion)" : "",
      (has(e, "jkr") || !adhesion_matters) ? "" : "omitted but would matter",
      "Bond number F_vdw/mg = " + g(n.bond) + " (F_vdw(h_min) = " + g(n.f_vdw) +
          " N drug-carrier); inertial pull at "
          "peak deceleration / F_vdw = " +
          g(pull / std::max(n.f_vdw, 1e-300)) + " (the detachment mechanism)");
  const double stk = n.stokes_time / window;
  // Drag rolls an adhered drug over the carrier once its moment about the contact, F_d r, exceeds the rolling
  // resistance mu_r' R* F_n with the adhesive load F_n ~ F_vdw (docs/impact.md, "Stage I air flow"; measured
  // in docs/results/impact-air-flow.md).
  const double rd = 0.5 * cc.drug.diameter;
  const double mu_r =
      dem::MaterialTable::combine(to_material(cc.drug, "d"), to_material(cc.carrier, "c")).mu_r;
  const double resist = has(e, "rolling") ? mu_r * (rd * rc / (rd + rc)) / rd * n.f_vdw : 0.0;
  const double drag_over_rolling = resist > 0 ? n.drag / resist : INFINITY;
  std::string drag_flag = (stk > 100 && n.drag_over_vdw < 1e-3) ? "included but cannot matter" : "";
  if (has(e, "drag") && n.drag > 0 && drag_over_rolling > 1)
    drag_flag = "the air alone rolls drug over the carrier (drag > rolling resistance): flow stripping";
  add("drag", drag_flag, stk < 10 ? "omitted but would matter" : "",
      "drug Re_p = " + g(n.re) + " at " + g(slip) + " m/s slip (" + c.flow +
          (layer ? ", at the carrier's top" : "") + "); Stokes time " + g(n.stokes_time) + " s = " + g(stk) +
          " x the end window (released fragments follow the air); drag / F_vdw = " + g(n.drag_over_vdw) +
          " (the air alone does not pull drug off when << 1); drag / rolling resistance = " +
          g(drag_over_rolling) + " (the air rolls drug over the carrier when > 1); Cunningham factor " +
          g(n.cunningham));
  add("gravity", n.bond > 1e3 ? "included but cannot matter" : "",
      n.bond < 10 ? "omitted but would matter" : "",
      "weight of a drug " + g(n.weight) + " N; Bond number " + g(n.bond) + "; harmless");
  L.push_back(
      {"lift (Saffman)", false, "",
       "not implemented; 1.615 d^2 sqrt(rho mu |G|) slip = " +
           g(1.615 * cc.drug.diameter * cc.drug.diameter * std::sqrt(rho_f * mu_f * shear_rate) * slip) +
           " N at G = " + g(shear_rate) + " 1/s: negligible against F_vdw"});
  L.push_back(
      {"brownian", false, "",
       "not implemented; rms displacement in the end window " +
           g(std::sqrt(2 * 1.380649e-23 * 293 / (3 * std::numbers::pi * mu_f * cc.drug.diameter) * window)) +
           " m: negligible"});
  return L;
}

std::vector<ExplainLine> explain_dem_scene(const Json& p) {
  std::vector<std::string> e = p.value("effects", std::vector<std::string>{});
  const double h_min = p.value("h_min", 0.4e-9);
  // the smallest particle and its material
  double dmin = INFINITY, rho = 1000, hamaker = 0, vmax = 0;
  std::string mat;
  auto consider = [&](const Json& o) {
    const double d = o.value("diameter", INFINITY);
    if (d < dmin) {
      dmin = d;
      mat = o.value("material", "");
    }
    if (o.contains("velocity")) {
      const Json& v = o["velocity"];
      vmax = std::max(
          vmax, std::sqrt(v[0].get<double>() * v[0].get<double>() + v[1].get<double>() * v[1].get<double>() +
                          v[2].get<double>() * v[2].get<double>()));
    }
  };
  for (const auto& o : p.value("particles", Json::array())) consider(o);
  for (const auto& o : p.value("generate", Json::array())) consider(o);
  if (p.contains("materials") && p["materials"].contains(mat)) {
    rho = p["materials"][mat].value("density", 1000.0);
    hamaker = p["materials"][mat].value("hamaker", 0.0);
  }
  double slip = 0;
  if (p.contains("flow") && p["flow"].contains("velocity")) {
    const Json& u = p["flow"]["velocity"];
    slip = std::sqrt(u[0].get<double>() * u[0].get<double>() + u[1].get<double>() * u[1].get<double>() +
                     u[2].get<double>() * u[2].get<double>());
  }
  std::vector<ExplainLine> L;
  if (!std::isfinite(dmin)) return L;
  const Numbers n = numbers(dmin, rho, hamaker, 0.5 * dmin, h_min, slip, 1.205, 1.81e-5);
  const double duration = p.value("duration", 0.0);
  auto line = [&](const std::string& name, const std::string& on_flag, const std::string& off_flag,
                  const std::string& nums) {
    const bool on = has(e, name);
    L.push_back({name, on, on ? on_flag : off_flag, nums});
  };
  line("hertz", "", has(e, "jkr") ? "" : "omitted but would matter", "normal contact");
  line("damping", "", "", "dissipation in contact");
  line("mindlin", "", "", "tangential contact force");
  line("rolling", "", "", "rolling resistance");
  line("vdw", hamaker <= 0 ? "included but cannot matter (Hamaker constant 0)" : "",
       (hamaker > 0 && n.bond > 1 && !has(e, "jkr")) ? "omitted but would matter" : "",
       "smallest particle " + g(dmin) + " m: Bond number F_vdw/mg = " + g(n.bond));
  line("drag", slip <= 0 ? "included but cannot matter (no flow)" : "",
       (slip > 0 && duration > 0.1 * n.stokes_time) ? "omitted but would matter" : "",
       "Re_p = " + g(n.re) + ", Stokes time " + g(n.stokes_time) + " s vs duration " + g(duration) +
           " s, drag/F_vdw = " + g(n.drag_over_vdw));
  line("gravity", (hamaker > 0 && n.bond > 1e3) ? "included but cannot matter" : "", "",
       "weight " + g(n.weight) + " N, Bond number " + g(n.bond) + ", largest speed " + g(vmax) + " m/s");
  return L;
}

std::string format_explain(const std::vector<ExplainLine>& lines) {
  std::ostringstream o;
  for (const auto& l : lines) {
    o << (l.active ? "  [on]  " : "  [off] ") << l.effect;
    if (!l.flag.empty()) o << "   <-- " << l.flag;
    o << "\n        " << l.numbers << "\n";
  }
  return o.str();
}

}  // namespace dpiflow::impact
