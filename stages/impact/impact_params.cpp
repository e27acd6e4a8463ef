#include "stages/impact/impact_params.hpp"

#include <cmath>
#include <numbers>

#include "engine/core/json_path.hpp"
#include "engine/core/param_spec.hpp"
#include "stages/impact/impact_model.hpp"
#include "stages/impact/materials.hpp"

namespace dpiflow::impact {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

using namespace dpiflow::param;

// density, hamaker, E, nu, friction, rolling, damping, surface energy of one body; defaults from a preset
void body_specs(std::vector<ParamSpec>& v, const std::string& g, const std::string& preset, bool with_size,
                double diameter, double dmin, double dmax) {
  const Json m = material_presets()[preset];
  if (with_size) {
    v.push_back(num(g + ".diameter", "m", "um", diameter, dmin, dmax, g + " diameter"));
    v.push_back(num(g + ".density", "kg/m^3", "", m["density"], 100.0, 30000.0, g + " density [seed]"));
  }
  v.push_back(num(g + ".hamaker", "J", "", m["hamaker"], 0.0, 1e-17, g + " Hamaker constant [seed]"));
  v.push_back(
      num(g + ".youngs_modulus", "Pa", "", m["youngs_modulus"], 1e5, 1e12,
          g + " Young's modulus, physical profile (stiffness: reduced replaces it by reduced_modulus)"));
  v.push_back(num(g + ".poisson", "", "", m["poisson"], 0.0, 0.499, g + " Poisson ratio [choice]"));
  v.push_back(num(g + ".friction", "", "", m["friction"], 0.0, 2.0, g + " sliding friction mu_s [choice]"));
  v.push_back(num(g + ".rolling_friction", "", "", m["rolling_friction"], 0.0, 1.0,
                  g + " rolling friction mu_r' (mu_r = mu_r' R*) [choice]"));
  v.push_back(
      num(g + ".damping", "", "", m["damping"], 0.0, 2.0, g + " damping c_n = c_t (Yu form) [choice]"));
  v.push_back(
      num(g + ".surface_energy", "J/m^2", "", m["surface_energy"], 0.0, 10.0,
          g + " surface energy for jkr; 0 = H/(18 pi h_min^2), the pull-off match of the Hamaker model"));
}

void coating_specs(std::vector<ParamSpec>& v) {
  v.push_back(integer("coating.seed", 1, 0.0, 2147483647.0, "seed of the random drug placement"));
  v.push_back(num("coating.shell_factor", "", "", 10.0, 1.5, 1000.0,
                  "volume of the placement shell / total drug volume [choice]"));
  v.push_back(num("coating.force_fraction", "", "", 0.05, 1e-4, 1.0,
                  "centripetal force m_d g_c as a fraction of F_vdw,drug-carrier(h_min) [choice]"));
  v.push_back(num("coating.damping_rate", "1/s", "", 1e6, 0.0, 1e10,
                  "global velocity damping while coating [choice]"));
  v.push_back(num("coating.max_time", "s", "us", 200e-6, 1e-7, 1e-2, "cap of each coating phase"));
}

void shared_specs(std::vector<ParamSpec>& v) {
  v.push_back(text("stiffness", "physical", {"physical", "reduced"},
                   "moduli: the materials' (physical) or reduced_modulus for every body (reduced)"));
  v.push_back(
      num("reduced_modulus", "Pa", "", 1e8, 1e5, 1e12, "Young's modulus of the reduced profile [choice]"));
  v.push_back(num("h_min", "m", "nm", 0.4e-9, 0.05e-9, 100e-9, "vdW minimum separation [choice]"));
  v.push_back(num("h_cut", "m", "nm", 100e-9, 1e-9, 10e-6, "vdW cut-off distance [choice]"));
  v.push_back(
      num("dt_factor", "", "", 0.1, 1e-3, 1.0, "time step = dt_factor x Rayleigh time of the drug [choice]"));
}

Json at(const Json& p, const std::string& path) {
  const Json* j = json_at(p, path);
  return j ? *j : Json();
}

Body body(const Json& p, const std::string& g, const std::string& preset, bool reduced, double e_reduced,
          double h_min) {
  const Json m = material_presets()[preset];
  Body b;
  b.diameter = number_at(p, g + ".diameter", 0);
  b.density = number_at(p, g + ".density", m["density"].get<double>());
  b.hamaker = number_at(p, g + ".hamaker", m["hamaker"].get<double>());
  b.youngs = reduced ? e_reduced : number_at(p, g + ".youngs_modulus", m["youngs_modulus"].get<double>());
  b.poisson = number_at(p, g + ".poisson", m["poisson"].get<double>());
  b.friction = number_at(p, g + ".friction", m["friction"].get<double>());
  b.rolling = number_at(p, g + ".rolling_friction", m["rolling_friction"].get<double>());
  b.damping = number_at(p, g + ".damping", m["damping"].get<double>());
  b.surface_energy = number_at(p, g + ".surface_energy", 0.0);
  if (b.surface_energy <= 0) b.surface_energy = b.hamaker / (18 * std::numbers::pi * h_min * h_min);
  return b;
}

std::vector<std::string> default_effects() {
  return {"hertz", "damping", "mindlin", "rolling", "vdw", "drag", "gravity"};
}

}  // namespace

std::vector<ParamSpec> coating_param_specs() {
  std::vector<ParamSpec> v;
  body_specs(v, "carrier", "lactose", true, 100e-6, 10e-6, 2e-3);
  body_specs(v, "drug", "mannitol", true, 2e-6, 0.1e-6, 50e-6);
  v.push_back(integer("drug_count", 0, 0.0, 200000.0, "number of drug particles; 0 = (D/d)^3 / 62.5 [seed]"));
  v.push_back(text("adhesion", "vdw", {"vdw", "jkr"}, "adhesion model while coating"));
  coating_specs(v);
  shared_specs(v);
  return v;
}

std::vector<ParamSpec> impact_param_specs() {
  std::vector<ParamSpec> v;
  body_specs(v, "carrier", "lactose", true, 100e-6, 10e-6, 2e-3);
  body_specs(v, "drug", "mannitol", true, 2e-6, 0.1e-6, 50e-6);
  body_specs(v, "wall", "wall", false, 0, 0, 0);
  v.push_back(integer("drug_count", 0, 0.0, 200000.0,
                      "number of drug particles; 0 = (D/d)^3 / 62.5 x drug_fraction_scale"));
  v.push_back(num("drug_fraction_scale", "", "", 1.0, 1e-4, 1.0,
                  "scales the default drug count (reduced-count CI runs); ignored when drug_count > 0"));
  coating_specs(v);
  shared_specs(v);
  v.push_back(num("velocity", "m/s", "", 15.0, 0.01, 200.0, "impact velocity"));
  v.push_back(num("angle", "rad", "deg", 45 * kDeg, 1 * kDeg, 90 * kDeg,
                  "impact angle from the wall plane; 90 deg = normal"));
  v.push_back(integer("orientation", 0, 0.0, 1e6,
                      "orientation index: seed of the random rotation of the coated carrier"));
  v.push_back(num("shear_velocity", "m/s", "", 20.0, 0.0, 200.0,
                  "air velocity parallel to the wall [seed]; with linear_shear, reached at shear_layer"));
  v.push_back(
      text("flow", "linear_shear", {"linear_shear", "uniform"},
           "flow profile: linear_shear = the seed's uniform shear flow, u = shear_velocity z / shear_layer "
           "(u = 0 at the wall); uniform = shear_velocity everywhere [choice]"));
  v.push_back(num("shear_layer", "m", "um", 1e-3, 1e-6, 1e-2,
                  "height at which linear_shear reaches shear_velocity: 1 mm = shear rate 2e4 1/s [choice]"));
  v.push_back(text_list("effects", default_effects(),
                        {"hertz", "jkr", "damping", "mindlin", "rolling", "vdw", "drag", "gravity"},
                        "effects of the impact scene"));
  v.push_back(text("drag_model", "di_felice", {"di_felice", "schiller_naumann"}, "drag correlation"));
  v.push_back(boolean("cunningham", false, "Cunningham slip correction of the drag"));
  v.push_back(
      num("dt", "s", "ns", 0.0, 0.0, 1e-6, "fixed time step; 0 = derived (Rayleigh and Hertz criteria)"));
  v.push_back(text("dt_rule", "adaptive", {"adaptive", "launch"},
                   "derived step (dt = 0): adaptive = after every step, 30 steps per Hertz contact at the "
                   "largest speed of approach among the pairs in range, capped at dt_factor x the Rayleigh "
                   "time; launch = once, at the impact speed [choice]"));
  v.push_back(num("end_window", "s", "us", 0.1e-3, 1e-6, 10e-3,
                  "stop when no drug changed class for this long after first contact [seed]"));
  v.push_back(num("max_time", "s", "us", 2e-3, 1e-6, 0.1, "hard cap of simulated time [choice]"));
  v.push_back(num("sample_interval", "s", "us", 1e-6, 1e-9, 1e-4, "classification interval [choice]"));
  v.push_back(
      num("h_link", "m", "nm", 0.4e-9, 0.0, 1e-6, "link distance of the classification [choice: h_min]"));
  v.push_back(
      num("link_hysteresis", "m", "nm", 1e-9, 0.0, 1e-6, "a link breaks only beyond h_link + this [choice]"));
  v.push_back(num("fine_size", "m", "um", 5e-6, 0.1e-6, 100e-6, "fine particle cut size"));
  v.push_back(
      text("fine_basis", "d_v", {"d_v", "d_a"}, "fine on the volume-equivalent or aerodynamic diameter"));
  v.push_back(num("launch_gap", "m", "um", -1.0, -1.0, 1e-3,
                  "lowest surface above the wall at launch; -1 = one drug diameter"));
  v.push_back(num("overlap_limit", "", "", 0.5, 0.01, 10.0, "guard: largest overlap / smaller radius"));
  v.push_back(
      num("pinch_overlap", "", "", 0.2, 0.0, 1.0,
          "a drug pressed by the carrier against the wall beyond this overlap / drug radius is embedded "
          "in the wall (deposited); 0 = off [choice]"));
  return v;
}

CoatingConfig coating_config(const Json& p) {
  CoatingConfig c;
  const bool reduced = at(p, "stiffness") == "reduced";
  const double er = number_at(p, "reduced_modulus", 1e8);
  c.h_min = number_at(p, "h_min", 0.4e-9);
  c.h_cut = number_at(p, "h_cut", 100e-9);
  c.carrier = body(p, "carrier", "lactose", reduced, er, c.h_min);
  c.drug = body(p, "drug", "mannitol", reduced, er, c.h_min);
  if (c.carrier.diameter <= 0) c.carrier.diameter = 100e-6;
  if (c.drug.diameter <= 0) c.drug.diameter = 2e-6;
  c.drug_count = static_cast<int>(number_at(p, "drug_count", 0));
  if (c.drug_count <= 0) c.drug_count = default_drug_count(c.carrier.diameter, c.drug.diameter);
  c.seed = static_cast<int>(number_at(p, "coating.seed", 1));
  c.shell_factor = number_at(p, "coating.shell_factor", 10);
  c.force_fraction = number_at(p, "coating.force_fraction", 0.05);
  c.damping_rate = number_at(p, "coating.damping_rate", 1e6);
  c.max_time = number_at(p, "coating.max_time", 200e-6);
  const Json ad = at(p, "adhesion");
  c.adhesion = ad.is_string() ? ad.get<std::string>() : "vdw";
  c.dt_factor = number_at(p, "dt_factor", 0.1);
  return c;
}

ImpactConfig impact_config(const Json& p) {
  ImpactConfig c;
  c.coating = coating_config(p);
  const Json eff = at(p, "effects");
  c.effects = eff.is_array() ? eff.get<std::vector<std::string>>() : default_effects();
  bool jkr = false;
  for (const auto& e : c.effects) jkr = jkr || e == "jkr";
  c.coating.adhesion = jkr ? "jkr" : "vdw";
  const int n = static_cast<int>(number_at(p, "drug_count", 0));
  if (n <= 0)
    c.coating.drug_count = std::max(
        1,
        static_cast<int>(std::lround(default_drug_count(c.coating.carrier.diameter, c.coating.drug.diameter) *
                                     number_at(p, "drug_fraction_scale", 1.0))));
  const bool reduced = at(p, "stiffness") == "reduced";
  c.wall = body(p, "wall", "wall", reduced, number_at(p, "reduced_modulus", 1e8), c.coating.h_min);
  c.velocity = number_at(p, "velocity", 15);
  c.angle = number_at(p, "angle", 45 * kDeg);
  c.orientation = static_cast<int>(number_at(p, "orientation", 0));
  c.shear_velocity = number_at(p, "shear_velocity", 20);
  const Json fl = at(p, "flow");
  if (fl.is_string()) c.flow = fl.get<std::string>();
  c.shear_layer = number_at(p, "shear_layer", 1e-3);
  const Json dm = at(p, "drag_model");
  if (dm.is_string()) c.drag_model = dm.get<std::string>();
  const Json cu = at(p, "cunningham");
  c.cunningham = cu.is_boolean() && cu.get<bool>();
  c.dt_factor = number_at(p, "dt_factor", 0.1);
  c.dt_fixed = number_at(p, "dt", 0);
  const Json dr = at(p, "dt_rule");
  if (dr.is_string()) c.dt_rule = dr.get<std::string>();
  c.end_window = number_at(p, "end_window", 0.1e-3);
  c.max_time = number_at(p, "max_time", 2e-3);
  c.sample_interval = number_at(p, "sample_interval", 1e-6);
  c.h_link = number_at(p, "h_link", 0.4e-9);
  c.link_hysteresis = number_at(p, "link_hysteresis", 1e-9);
  c.fine_size = number_at(p, "fine_size", 5e-6);
  const Json fb = at(p, "fine_basis");
  if (fb.is_string()) c.fine_basis = fb.get<std::string>();
  c.launch_gap = number_at(p, "launch_gap", -1);
  c.overlap_limit = number_at(p, "overlap_limit", 0.5);
  c.pinch_overlap = number_at(p, "pinch_overlap", 0.2);
  return c;
}

Json coating_params_from_impact(const Json& p) {
  // exactly the parameters the coated state depends on
  Json out = Json::object();
  const ImpactConfig c = impact_config(p);
  for (const char* g : {"carrier", "drug"}) {
    Json b = Json::object();
    const Json* src = json_at(p, g);
    if (src && src->is_object()) b = *src;
    out[g] = b;
  }
  out["drug_count"] = c.coating.drug_count;
  out["adhesion"] = c.coating.adhesion;
  for (const char* k : {"stiffness", "reduced_modulus", "h_min", "h_cut", "dt_factor"})
    if (const Json* j = json_at(p, k)) out[k] = *j;
  if (const Json* j = json_at(p, "coating")) out["coating"] = *j;
  return out;
}

}  // namespace dpiflow::impact
