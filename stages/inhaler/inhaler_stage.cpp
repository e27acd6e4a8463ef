#include "stages/inhaler/inhaler_stage.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/core/json_path.hpp"
#include "engine/core/param_spec.hpp"
#include "engine/core/units.hpp"
#include "stages/dem/flow/lattice.hpp"
#include "stages/dem/flow/swirl.hpp"
#include "stages/inhaler/carrier_tracker.hpp"
#include "stages/inhaler/inhaler_stats.hpp"
#include "stages/inhaler/register.hpp"

namespace dpiflow::inhaler {

namespace {

constexpr double kPi = 3.14159265358979323846;

using namespace dpiflow::param;

double get_num(const Json& p, const std::string& path, double def) {
  const Json* v = json_at(p, path);
  if (!v || v->is_null()) return def;
  if (!v->is_number()) throw StageError("params." + path + ": expected a number");
  return v->get<double>();
}
std::string get_str(const Json& p, const std::string& path, const std::string& def) {
  const Json* v = json_at(p, path);
  if (!v || v->is_null()) return def;
  if (!v->is_string()) throw StageError("params." + path + ": expected a string");
  return v->get<std::string>();
}
bool get_bool(const Json& p, const std::string& path, bool def) {
  const Json* v = json_at(p, path);
  if (!v || v->is_null()) return def;
  if (!v->is_boolean()) throw StageError("params." + path + ": expected true or false");
  return v->get<bool>();
}
void set_path(Json& p, const std::string& path, const Json& value) {
  if (p.contains(path)) {
    p[path] = value;
    return;
  }
  Json* cur = &p;
  std::size_t pos = 0;
  while (true) {
    const auto dot = path.find('.', pos);
    const std::string key = path.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
    if (dot == std::string::npos) {
      (*cur)[key] = value;
      return;
    }
    if (!cur->contains(key) || !(*cur)[key].is_object()) (*cur)[key] = Json::object();
    cur = &(*cur)[key];
    pos = dot + 1;
  }
}

const std::vector<std::string> kEffects = {"drag", "gravity", "saffman", "magnus", "turbulent_dispersion"};

std::vector<ParamSpec> schema() {
  const dem::AerolizerParams g;
  const dem::SwirlParams s;
  const InhalerConfig d;
  std::vector<ParamSpec> p;
  p.push_back(integer("seed", 1, 0, 9.2e18, "random seed (injection offsets, sizes, turbulent eddies)"));
  p.push_back(num("inlet_velocity", "m/s", "m/s", 0.0, 0.0, 300.0,
                  "air velocity in each inlet slot (0 = from flow_rate; both 0 = 40 m/s)"));
  p.push_back(num("flow_rate", "m^3/s", "L/min", 0.0, 0.0, 0.02,
                  "volumetric flow rate Q = 2 A_slot V (0 = from inlet_velocity)"));
  // carriers
  p.push_back(
      num("carrier.diameter", "m", "um", 100e-6, 1e-6, 1e-3, "carrier diameter (median for log-normal)"));
  p.push_back(
      text("carrier.distribution", "mono", {"mono", "uniform", "lognormal"}, "carrier size distribution"));
  p.push_back(num("carrier.diameter_min", "m", "um", 70e-6, 1e-6, 1e-3,
                  "smallest carrier (uniform, log-normal clip)"));
  p.push_back(num("carrier.diameter_max", "m", "um", 130e-6, 1e-6, 1e-3,
                  "largest carrier (uniform, log-normal clip)"));
  p.push_back(num("carrier.sigma_g", "", "", 1.2, 1.0, 5.0, "geometric standard deviation (log-normal)"));
  p.push_back(
      num("carrier.density", "kg/m^3", "kg/m^3", 1590.0, 100.0, 20000.0, "carrier density (lactose 1590)"));
  p.push_back(integer("carrier.count", 1000, 1, 1e6, "number of carriers (paper: 1,000 and 8,000 agree)"));
  p.push_back(text("carrier.material", "lactose", {}, "label of the carrier material (informational)"));
  // geometry
  auto geo = [&](const std::string& k, double v, const std::string& doc) {
    p.push_back(num("geometry." + k, "m", "mm", v, 1e-5, 0.2, doc));
  };
  geo("chamber_radius", g.chamber_radius, "swirl chamber radius [E]");
  geo("chamber_height", g.chamber_height, "swirl chamber height [E]");
  geo("slot_height", g.slot_height, "axial size of each inlet slot, at the chamber base [E]");
  geo("slot_length", g.slot_length,
      "circumferential size of each inlet slot [E] (area 23 mm^2 per slot [D])");
  geo("capsule_length", g.capsule_length, "capsule length (size 3) [M]");
  geo("capsule_diameter", g.capsule_diameter, "capsule diameter (size 3) [M]");
  geo("capsule_height", g.capsule_height, "height of the capsule axis above the chamber base [E]");
  geo("grid_thickness", g.grid_thickness, "grid plate thickness [E]");
  geo("grid_hole_diameter", g.grid_hole_diameter, "grid hole diameter [E]");
  geo("grid_pitch", g.grid_pitch, "grid hole pitch, square pattern [E]");
  geo("barrel_radius", g.barrel_radius, "barrel (mouthpiece bore) radius [E]");
  geo("barrel_length", g.barrel_length, "barrel length from the chamber top to the exit [E]");
  p.push_back(num("geometry.inlet_sector", "rad", "deg", g.inlet_sector, 0.0, 2 * kPi,
                  "angle downstream of each slot whose base/side-wall hits are region `inlet`"));
  p.push_back(num("geometry.capsule_phase", "rad", "deg", 0.0, -2 * kPi, 2 * kPi, "capsule angle at t = 0"));
  // flow
  p.push_back(
      text("flow.model", "swirl", {"swirl", "lattice"}, "flow field: analytic swirl or an imported lattice"));
  p.push_back(
      text("flow.lattice_file", "", {}, "CSV x,y,z,Ux,Uy,Uz[,k,epsilon] (SI) for flow.model = lattice"));
  p.push_back(num("flow.lattice_reference_velocity", "m/s", "m/s", 40.0, 1e-3, 1000.0,
                  "inlet velocity the lattice was computed for (rescaled to inlet_velocity)"));
  p.push_back(num("flow.core_radius", "m", "mm", s.core_radius, 1e-5, 0.1, "Lamb-Oseen core radius"));
  p.push_back(num("flow.peak_ratio", "", "", s.peak_ratio, 0.1, 10.0, "peak tangential velocity / V"));
  p.push_back(
      num("flow.wall_layer", "m", "mm", s.wall_layer, 1e-6, 0.01, "wall-layer thickness (side wall, base)"));
  p.push_back(num("flow.top_layer", "m", "mm", s.top_layer, 1e-6, 0.01, "swirl layer under the chamber top"));
  p.push_back(num("flow.jet_amplitude", "", "", s.jet_amplitude, 0.0, 5.0, "inlet-jet extra u_theta / V"));
  p.push_back(num("flow.jet_decay", "rad", "deg", s.jet_decay, 1e-3, 20.0, "inlet-jet decay angle"));
  p.push_back(num("flow.jet_width", "m", "mm", s.jet_width, 1e-6, 0.01, "inlet-jet radial width"));
  p.push_back(num("flow.wall_through_flow", "", "", s.wall_through_flow, -2.0, 2.0,
                  "near-wall circulation: peak side-wall up-flow / V (calibrates residence times)"));
  p.push_back(num("flow.end_wall_through_flow", "", "", s.end_wall_through_flow, 0.0, 1.0,
                  "fraction of Q reaching the exit through the end-wall layer under the chamber top [E]"));
  p.push_back(num("flow.end_wall_layer", "m", "mm", s.end_wall_layer, 1e-6, 0.01,
                  "thickness scale of that end-wall inflow layer (peak inflow one layer below the top) [E]"));
  p.push_back(num("flow.grid_residual_swirl", "", "", s.grid_residual_swirl, 0.0, 1.0,
                  "swirl left after the grid (standard grid ~0.05, cross-grid larger)"));
  p.push_back(num("flow.turbulence_intensity_chamber", "", "", s.turbulence_intensity_chamber, 0.0, 2.0,
                  "u'/V in the chamber"));
  p.push_back(num("flow.turbulence_intensity_barrel", "", "", s.turbulence_intensity_barrel, 0.0, 2.0,
                  "u'/U in the barrel"));
  // effects
  p.push_back(text_list("effects", Json::array({"drag", "gravity", "turbulent_dispersion"}), kEffects,
                        "forces on the carriers; an effect left out costs nothing"));
  p.push_back(text("drag_model", "schiller_naumann", {"schiller_naumann", "di_felice"}, "drag correlation"));
  // collisions
  p.push_back(text("collision.model", "impulse", {"impulse", "soft"},
                   "carrier-wall impacts: hard-sphere impulse or soft Hertz contact sub-stepped"));
  p.push_back(num("collision.restitution", "", "", d.restitution, 0.0, 1.0, "carrier-wall restitution"));
  p.push_back(num("collision.friction", "", "", d.friction, 0.0, 5.0, "carrier-wall friction coefficient"));
  p.push_back(num("collision.rolling_friction", "", "", d.rolling_friction, 0.0, 1.0,
                  "rolling-resistance coefficient in enduring contacts"));
  p.push_back(num("collision.carrier_restitution", "", "", d.carrier_restitution, 0.0, 1.0,
                  "carrier-carrier restitution"));
  p.push_back(
      num("collision.carrier_friction", "", "", d.carrier_friction, 0.0, 5.0, "carrier-carrier friction"));
  p.push_back(num("collision.v_min", "m/s", "m/s", d.v_min, 0.0, 10.0,
                  "approach speed below which a touch is an enduring contact, not an impact"));
  p.push_back(boolean("collision.carrier_carrier", true, "detect carrier-carrier collisions"));
  p.push_back(
      num("collision.youngs_modulus", "Pa", "Pa", d.youngs_modulus, 1e6, 1e12, "carrier E (soft model)"));
  p.push_back(num("collision.poisson", "", "", d.poisson, 0.0, 0.5, "carrier Poisson ratio (soft model)"));
  p.push_back(num("collision.wall_youngs_modulus", "Pa", "Pa", d.wall_youngs_modulus, 1e6, 1e12,
                  "device E (soft model)"));
  p.push_back(
      num("collision.wall_poisson", "", "", d.wall_poisson, 0.0, 0.5, "device Poisson ratio (soft model)"));
  // injection and stepping
  p.push_back(num("injection.duration", "s", "s", d.injection_duration, 0.0, 100.0,
                  "carriers leave the capsule ends evenly over this time, alternating ends; 0: the capsule "
                  "emptying time injection.capsule_revolutions / spin rate"));
  p.push_back(num("injection.capsule_revolutions", "", "", d.capsule_revolutions, 1e-3, 1e5,
                  "turns of the capsule while it empties (used when injection.duration is 0): 70 give 0.85 s "
                  "at 40 m/s, the emptying time falls as 1/Q [E]"));
  p.push_back(num("injection.radial_velocity", "m/s", "m/s", d.injection_radial_velocity, 0.0, 100.0,
                  "outward speed along the capsule axis, added to the spin velocity omega x r [E]"));
  p.push_back(
      num("end_time", "s", "s", d.end_time, 1e-6, 100.0, "time cap; carriers still inside are retained"));
  p.push_back(num("sync_step", "s", "s", d.sync_step, 1e-8, 1e-2, "carrier-carrier search interval"));
  p.push_back(num("max_travel", "m", "mm", d.max_travel, 1e-6, 0.01, "longest free-flight step"));
  p.push_back(
      num("merge_time", "s", "s", d.merge_time, 0.0, 1.0, "gap that still continues an enduring contact"));
  p.push_back(num("series_bin", "s", "s", d.series_bin, 1e-5, 10.0, "bin width of the result's time series"));
  return p;
}

Json normalize(const Json& params, std::vector<Diagnostic>& problems) {
  Json p = params;
  dem::AerolizerParams g;
  g.slot_height = get_num(p, "geometry.slot_height", g.slot_height);
  g.slot_length = get_num(p, "geometry.slot_length", g.slot_length);
  double v = get_num(p, "inlet_velocity", 0), q = get_num(p, "flow_rate", 0);
  if (v > 0 && q > 0) {
    const double q_from_v = dem::flow_rate_from_inlet_velocity(g, v);
    if (std::abs(q - q_from_v) > 1e-6 * q) {
      Diagnostic d;
      d.path = "flow_rate";
      d.message = "give inlet_velocity or flow_rate, not both (they are tied by Q = 2 A_slot V = " +
                  std::to_string(q_from_v * 60000) + " L/min for inlet_velocity " + std::to_string(v) +
                  " m/s)";
      problems.push_back(d);
      return p;
    }
  }
  if (v <= 0 && q <= 0) v = 40.0;
  if (v <= 0) v = dem::inlet_velocity_from_flow_rate(g, q);
  q = dem::flow_rate_from_inlet_velocity(g, v);
  set_path(p, "inlet_velocity", canonical_double(v));
  set_path(p, "flow_rate", canonical_double(q));
  return p;
}

void check(const Json& params, std::vector<Diagnostic>& problems) {
  try {
    const auto cfg = config_from_params(params);
    (void)cfg;
  } catch (const StageError& e) {
    Diagnostic d;
    const std::string msg = e.what();
    const auto colon = msg.find(": ");
    if (msg.rfind("params.", 0) == 0 && colon != std::string::npos) {
      d.path = msg.substr(7, colon - 7);
      d.message = msg.substr(colon + 2);
    } else {
      d.message = msg;
    }
    problems.push_back(d);
  }
}

}  // namespace

InhalerConfig config_from_params(const Json& p) {
  InhalerConfig c;
  auto& g = c.geometry;
  g.chamber_radius = get_num(p, "geometry.chamber_radius", g.chamber_radius);
  g.chamber_height = get_num(p, "geometry.chamber_height", g.chamber_height);
  g.slot_height = get_num(p, "geometry.slot_height", g.slot_height);
  g.slot_length = get_num(p, "geometry.slot_length", g.slot_length);
  g.capsule_length = get_num(p, "geometry.capsule_length", g.capsule_length);
  g.capsule_diameter = get_num(p, "geometry.capsule_diameter", g.capsule_diameter);
  g.capsule_height = get_num(p, "geometry.capsule_height", g.capsule_height);
  g.capsule_phase = get_num(p, "geometry.capsule_phase", g.capsule_phase);
  g.grid_thickness = get_num(p, "geometry.grid_thickness", g.grid_thickness);
  g.grid_hole_diameter = get_num(p, "geometry.grid_hole_diameter", g.grid_hole_diameter);
  g.grid_pitch = get_num(p, "geometry.grid_pitch", g.grid_pitch);
  g.barrel_radius = get_num(p, "geometry.barrel_radius", g.barrel_radius);
  g.barrel_length = get_num(p, "geometry.barrel_length", g.barrel_length);
  g.inlet_sector = get_num(p, "geometry.inlet_sector", g.inlet_sector);
  if (auto why = g.validate(); !why.empty()) throw StageError("params.geometry: " + why);

  double v = get_num(p, "inlet_velocity", 0), q = get_num(p, "flow_rate", 0);
  if (v <= 0 && q > 0) v = dem::inlet_velocity_from_flow_rate(g, q);
  if (v <= 0) v = 40.0;
  c.inlet_velocity = v;

  c.diameter = get_num(p, "carrier.diameter", c.diameter);
  const std::string dist = get_str(p, "carrier.distribution", "mono");
  c.distribution = dist == "uniform"     ? SizeDistribution::Uniform
                   : dist == "lognormal" ? SizeDistribution::LogNormal
                                         : SizeDistribution::Mono;
  c.diameter_min = get_num(p, "carrier.diameter_min", c.diameter_min);
  c.diameter_max = get_num(p, "carrier.diameter_max", c.diameter_max);
  if (c.distribution != SizeDistribution::Mono && !(c.diameter_min < c.diameter_max))
    throw StageError("params.carrier.diameter_max: must exceed carrier.diameter_min");
  c.sigma_g = get_num(p, "carrier.sigma_g", c.sigma_g);
  c.density = get_num(p, "carrier.density", c.density);
  c.count = static_cast<int>(get_num(p, "carrier.count", c.count));

  c.flow_model = get_str(p, "flow.model", "swirl");
  c.lattice_file = get_str(p, "flow.lattice_file", "");
  c.lattice_reference_velocity = get_num(p, "flow.lattice_reference_velocity", 40.0);
  if (c.flow_model == "lattice" && c.lattice_file.empty())
    throw StageError("params.flow.lattice_file: required when flow.model is 'lattice'");
  auto& s = c.swirl;
  s.core_radius = get_num(p, "flow.core_radius", s.core_radius);
  s.peak_ratio = get_num(p, "flow.peak_ratio", s.peak_ratio);
  s.wall_layer = get_num(p, "flow.wall_layer", s.wall_layer);
  s.top_layer = get_num(p, "flow.top_layer", s.top_layer);
  s.jet_amplitude = get_num(p, "flow.jet_amplitude", s.jet_amplitude);
  s.jet_decay = get_num(p, "flow.jet_decay", s.jet_decay);
  s.jet_width = get_num(p, "flow.jet_width", s.jet_width);
  s.wall_through_flow = get_num(p, "flow.wall_through_flow", s.wall_through_flow);
  s.end_wall_through_flow = get_num(p, "flow.end_wall_through_flow", s.end_wall_through_flow);
  s.end_wall_layer = get_num(p, "flow.end_wall_layer", s.end_wall_layer);
  s.grid_residual_swirl = get_num(p, "flow.grid_residual_swirl", s.grid_residual_swirl);
  s.turbulence_intensity_chamber =
      get_num(p, "flow.turbulence_intensity_chamber", s.turbulence_intensity_chamber);
  s.turbulence_intensity_barrel =
      get_num(p, "flow.turbulence_intensity_barrel", s.turbulence_intensity_barrel);
  if (auto why = s.validate(); !why.empty()) throw StageError("params.flow: " + why);

  c.drag = c.gravity = c.saffman = c.magnus = c.turbulent_dispersion = false;
  const Json* eff = json_at(p, "effects");
  const Json effects =
      eff && eff->is_array() ? *eff : Json::array({"drag", "gravity", "turbulent_dispersion"});
  for (const auto& e : effects) {
    const std::string n = e.is_string() ? e.get<std::string>() : "";
    if (n == "drag")
      c.drag = true;
    else if (n == "gravity")
      c.gravity = true;
    else if (n == "saffman")
      c.saffman = true;
    else if (n == "magnus")
      c.magnus = true;
    else if (n == "turbulent_dispersion")
      c.turbulent_dispersion = true;
    else
      throw StageError("params.effects: unknown effect '" + n + "'");
  }
  c.drag_law = get_str(p, "drag_model", "schiller_naumann") == "di_felice" ? DragLaw::DiFelice
                                                                           : DragLaw::SchillerNaumann;
  c.collision_model =
      get_str(p, "collision.model", "impulse") == "soft" ? CollisionModel::Soft : CollisionModel::Impulse;
  c.restitution = get_num(p, "collision.restitution", c.restitution);
  c.friction = get_num(p, "collision.friction", c.friction);
  c.rolling_friction = get_num(p, "collision.rolling_friction", c.rolling_friction);
  c.carrier_restitution = get_num(p, "collision.carrier_restitution", c.carrier_restitution);
  c.carrier_friction = get_num(p, "collision.carrier_friction", c.carrier_friction);
  c.v_min = get_num(p, "collision.v_min", c.v_min);
  c.carrier_carrier = get_bool(p, "collision.carrier_carrier", true);
  c.youngs_modulus = get_num(p, "collision.youngs_modulus", c.youngs_modulus);
  c.poisson = get_num(p, "collision.poisson", c.poisson);
  c.wall_youngs_modulus = get_num(p, "collision.wall_youngs_modulus", c.wall_youngs_modulus);
  c.wall_poisson = get_num(p, "collision.wall_poisson", c.wall_poisson);
  c.injection_duration = get_num(p, "injection.duration", c.injection_duration);
  c.capsule_revolutions = get_num(p, "injection.capsule_revolutions", c.capsule_revolutions);
  c.injection_radial_velocity = get_num(p, "injection.radial_velocity", c.injection_radial_velocity);
  c.end_time = get_num(p, "end_time", c.end_time);
  c.sync_step = get_num(p, "sync_step", c.sync_step);
  c.max_travel = get_num(p, "max_travel", c.max_travel);
  c.merge_time = get_num(p, "merge_time", c.merge_time);
  c.series_bin = get_num(p, "series_bin", c.series_bin);
  c.seed = static_cast<std::uint64_t>(get_num(p, "seed", 1));
  const double dmax = c.distribution == SizeDistribution::Mono ? c.diameter : c.diameter_max;
  const double gap = g.chamber_radius - 0.5 * g.capsule_length;
  if (dmax + 2e-6 > gap)
    throw StageError("params.carrier.diameter: carriers up to " + std::to_string(dmax * 1e6) +
                     " um do not fit between the capsule end and the chamber wall (" +
                     std::to_string(gap * 1e6) + " um)");
  if (dmax >= g.grid_hole_diameter)
    throw StageError(
        "params.carrier.diameter: carriers must be smaller than the grid holes "
        "(geometry.grid_hole_diameter)");
  return c;
}

std::unique_ptr<dem::FlowField> make_flow(const InhalerConfig& cfg) {
  const double q = dem::flow_rate_from_inlet_velocity(cfg.geometry, cfg.inlet_velocity);
  if (cfg.flow_model == "lattice") {
    auto lf = std::make_unique<dem::LatticeFlow>(
        dem::LatticeFlow::from_csv(cfg.lattice_file, cfg.lattice_reference_velocity));
    lf->set_velocity(cfg.inlet_velocity);
    return lf;
  }
  return std::make_unique<dem::SwirlFlow>(cfg.geometry, cfg.swirl, cfg.inlet_velocity, dem::capsule_omega(q));
}

RunLog run_inhaler(const InhalerConfig& cfg, const std::function<bool(double)>& progress) {
  auto flow = make_flow(cfg);
  CarrierTracker tr(cfg, *flow);
  tr.inject_from_capsule();
  tr.run(progress);
  return tr.log();
}

StageOutput make_output(const InhalerConfig& cfg, const RunLog& log, StageContext* ctx) {
  StageOutput out;
  const double q = dem::flow_rate_from_inlet_velocity(cfg.geometry, cfg.inlet_velocity);
  out.result = summarize(log, cfg.series_bin);
  out.result["inlet_velocity"] = cfg.inlet_velocity;
  out.result["flow_rate"] = q;
  out.result["flow_rate_l_min"] = q * 60000.0;
  out.result["capsule_rpm"] = 45.0 * q * 60000.0;
  out.result["injection_duration_s"] = emptying_time(cfg);
  out.result["region_names"] = dem::aerolizer_region_names();

  const std::vector<std::string> col_columns = {"carrier",
                                                "k",
                                                "t_s",
                                                "partner",
                                                "partner_id",
                                                "region",
                                                "x_m",
                                                "y_m",
                                                "z_m",
                                                "vn_m_s",
                                                "vt_m_s",
                                                "impact_velocity_m_s",
                                                "impact_angle_deg",
                                                "energy_j",
                                                "energy_normal_j",
                                                "carrier_diameter_um"};
  // Millions of rows: streamed through the context's sink (a worker writes them to a row file as they come)
  // instead of being built as a table of JSON cells (about 0.7 KB per row).
  StageContext local;
  RowWriter& col = (ctx ? *ctx : local).rows("inhaler_collision", col_columns);
  std::vector<std::string> region_names;  // region_name() of 0 .. kRegionCount + 1, then "unknown"
  for (int r = 0; r <= dem::kRegionCount + 2; ++r) region_names.push_back(region_name(r));
  for (const auto& e : log.impacts) {
    const auto ri = std::size_t(std::clamp(e.region, 0, dem::kRegionCount + 2));
    const std::string_view reg = e.region < 0 ? region_names.back() : region_names[ri];
    col.append({e.carrier, e.k, e.t, e.with_carrier ? "carrier" : "wall", e.partner_id, reg, e.x, e.y, e.z,
                e.vn, e.vt, e.v, e.angle_deg, e.energy, e.energy_normal, e.diameter * 1e6});
  }
  if (!ctx) out.tables["inhaler_collision"] = std::move(local.take_rows().at("inhaler_collision"));

  Rows car;
  car.columns = {"carrier",  "carrier_diameter_um", "inject_time_s",  "exit_time_s",
                 "retained", "n_impacts",           "n_wall_impacts", "n_carrier_impacts"};
  for (const auto& c : log.carriers)
    car.data.push_back(
        Json::array({c.id, c.diameter * 1e6, c.t_inject, c.exited ? Json(c.exit_time) : Json(nullptr),
                     c.exited ? 0 : 1, c.n_impacts, c.n_wall, c.n_carrier}));
  out.tables["inhaler_carrier"] = std::move(car);

  Rows con;
  con.columns = {"carrier",      "region",  "t_start_s", "t_end_s", "duration_s", "slip_m",
                 "dissipated_j", "touches", "x_m",       "y_m",     "z_m",        "carrier_diameter_um"};
  for (const auto& c : log.contacts)
    con.data.push_back(Json::array({c.carrier, region_name(c.region), c.t_start, c.t_end, c.duration, c.slip,
                                    c.dissipated, c.touches, c.x, c.y, c.z, c.diameter * 1e6}));
  out.tables["inhaler_contact"] = std::move(con);

  std::size_t lost = 0;
  for (const auto& c : log.carriers) lost += c.lost;
  if (lost)
    out.warnings.push_back(std::to_string(lost) + " carriers left the fluid volume without exiting (bug)");
  if (log.counters.end_reason == "time cap")
    out.warnings.push_back("time cap reached with " +
                           std::to_string(out.result["retained"].get<std::size_t>()) + " carriers retained");
  return out;
}

StageSpec inhaler_stage_spec() {
  StageSpec s;
  s.name = "inhaler";
  s.version = "2";  // 2: carriers released over the capsule emptying time (was 0.2 s)
  s.doc = "stage II: carriers from the spinning capsule through the Aerolizer's swirl, every impact logged";
  s.params = schema();
  auto C = [](const std::string& n, ColumnType t, const std::string& doc) { return ColumnSpec{n, t, doc}; };
  const auto R = ColumnType::Real, I = ColumnType::Integer, T = ColumnType::Text;
  s.tables.push_back(TableSpec{
      "inhaler_collision",
      {C("carrier", I, "carrier id"), C("k", I, "index in the carrier's history, from 1"),
       C("t_s", R, "time of the impact"), C("partner", T, "'wall' or 'carrier'"),
       C("partner_id", I, "other carrier's id, or the wall region index"),
       C("region", T,
         "wall region (chamber_base, side_wall, chamber_top, inlet, capsule, grid_face, grid_hole, "
         "barrel) or, for carrier pairs, chamber/barrel"),
       C("x_m", R, "contact point"), C("y_m", R, ""), C("z_m", R, "along the device axis, 0 = chamber base"),
       C("vn_m_s", R, "normal approach speed"), C("vt_m_s", R, "tangential relative speed"),
       C("impact_velocity_m_s", R, "|relative velocity|"),
       C("impact_angle_deg", R, "asin(vn/v), 90 = normal"),
       C("energy_j", R, "0.5 m* v^2 (m* = m for walls, reduced mass for pairs)"),
       C("energy_normal_j", R, "0.5 m* vn^2"), C("carrier_diameter_um", R, "")},
      "one row per impact (approach speed above collision.v_min)"});
  s.tables.push_back(TableSpec{
      "inhaler_carrier",
      {C("carrier", I, ""), C("carrier_diameter_um", R, ""), C("inject_time_s", R, "left the capsule"),
       C("exit_time_s", R, "crossed the exit (NULL if retained)"),
       C("retained", I, "1 if still inside at the end"), C("n_impacts", I, "impacts in its history"),
       C("n_wall_impacts", I, ""), C("n_carrier_impacts", I, "")},
      "one row per carrier"});
  s.tables.push_back(TableSpec{
      "inhaler_contact",
      {C("carrier", I, ""), C("region", T, "region where it began"), C("t_start_s", R, ""),
       C("t_end_s", R, ""), C("duration_s", R, "time in contact"),
       C("slip_m", R, "slip distance at the contact point"),
       C("dissipated_j", R, "energy removed by the contact"), C("touches", I, "touch-downs merged"),
       C("x_m", R, "where it began"), C("y_m", R, ""), C("z_m", R, ""), C("carrier_diameter_um", R, "")},
      "enduring contacts: sliding/rolling and sub-v_min touches, kept out of the impact counts"});
  const std::vector<ViewParamColumn> vp = {{"inlet_velocity_m_s", "inlet_velocity", 1.0},
                                           {"flow_rate_l_min", "flow_rate", 60000.0}};
  s.views.push_back(ViewSpec{"collision", "inhaler_collision", vp, false, "every logged impact"});
  s.views.push_back(
      ViewSpec{"carrier_exit", "inhaler_carrier", vp, true, "exit time and impacts per carrier"});
  s.views.push_back(ViewSpec{"enduring_contact", "inhaler_contact", vp, false, "enduring contacts"});
  s.normalize = normalize;
  s.check = check;
  s.run = [](const StageInput& in, StageContext& ctx) {
    InhalerConfig cfg = config_from_params(in.params);
    RunLog log;
    try {
      log = run_inhaler(cfg, [&ctx](double f) {
        ctx.progress(f, "device time");
        return !ctx.cancelled();
      });
    } catch (const std::runtime_error& e) {
      throw StageError(std::string("inhaler: ") + e.what());
    } catch (const std::invalid_argument& e) {
      throw StageError(std::string("inhaler: ") + e.what());
    }
    if (log.counters.end_reason == "cancelled") throw StageError("inhaler: cancelled");
    auto out = make_output(cfg, log, &ctx);
    if (!all_finite(out.result)) throw StageError("inhaler: non-finite value in the summary");
    return out;
  };
  return s;
}

}  // namespace dpiflow::inhaler

namespace dpiflow {
void register_inhaler_stages(StageRegistry& registry) {
  registry.add(inhaler::inhaler_stage_spec());
}
}  // namespace dpiflow
