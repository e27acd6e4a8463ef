// The `coating` and `impact` stage declarations: schemas, tables, views, and the run functions.
#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>

#include "engine/core/json_path.hpp"
#include "stages/impact/impact_model.hpp"
#include "stages/impact/impact_params.hpp"
#include "stages/impact/impact_stages.hpp"
#include "stages/impact/materials.hpp"

namespace dpiflow::impact {
namespace {

ColumnSpec col(std::string name, ColumnType t, std::string doc) {
  return {std::move(name), t, std::move(doc)};
}

std::vector<ViewParamColumn> impact_view_params() {
  return {{"carrier_diameter_um", "carrier.diameter", 1e6},
          {"drug_diameter_um", "drug.diameter", 1e6},
          {"velocity_m_s", "velocity", 1.0},
          {"angle_deg", "angle", 180.0 / std::numbers::pi},
          {"orientation", "orientation", 1.0},
          {"shear_velocity_m_s", "shear_velocity", 1.0},
          {"stiffness", "stiffness", 1.0},
          {"dt_rule", "dt_rule", 1.0},
          {"dt_factor", "dt_factor", 1.0},
          {"link_hysteresis_nm", "link_hysteresis", 1e9}};
}

StageOutput run_coating(const StageInput& in, StageContext& ctx) {
  const CoatingConfig cfg = coating_config(in.params);
  const CoatedState st = coat(cfg, &ctx);
  StageOutput out;
  out.result = st.to_json();
  if (!st.settled)
    out.warnings.push_back(
        "coating: a phase reached coating.max_time before the speed criterion (max speed " +
        std::to_string(st.max_speed) + " m/s)");
  if (!in.artefact_dir.empty()) {
    std::ofstream f(in.artefact_dir + "/coated.json");
    f << out.result.dump();
  }
  return out;
}

StageOutput run_impact_stage(const StageInput& in, StageContext& ctx) {
  const ImpactConfig cfg = impact_config(in.params);
  CoatedState coated;
  bool have = false;
  for (const auto& up : in.upstream)
    if (up.stage == "coating" && up.result.contains("particles")) {
      coated = CoatedState::from_json(up.result);
      have = true;
    }
  if (!have) coated = coat(cfg.coating, &ctx);  // called directly (tests): the same pure function
  if (static_cast<int>(coated.drugs.size()) != cfg.coating.drug_count)
    throw StageError("impact: the coated state has " + std::to_string(coated.drugs.size()) +
                     " drug particles, the parameters ask for " + std::to_string(cfg.coating.drug_count));
  const ImpactOutcome o = run_impact(cfg, coated, &ctx);
  StageOutput out;
  out.warnings = o.warnings;
  Json& r = out.result;
  r["aerosol_fraction"] = o.af;
  r["fpf_aerosol"] = o.fpf_aerosol;
  r["fpf_loaded"] = o.fpf_loaded;
  r["rpf_loaded"] = o.rpf;
  r["dpf_loaded"] = o.dpf;
  r["drug_count"] = o.drug_count;
  r["n_fragments"] = o.fragments.size();
  r["dt_s"] = o.dt;
  r["dt_min_s"] = o.dt_min;
  r["dt_max_s"] = o.dt_max;
  r["steps"] = o.steps;
  r["particle_steps"] = o.particle_steps;
  r["rebuilds"] = o.rebuilds;
  r["embedded_count"] = o.embedded;
  r["end_time_s"] = o.end_time;
  r["first_contact_s"] = o.first_contact;
  r["end_reason"] = o.end_reason;
  Rows res;
  res.columns = {"aerosol_fraction", "fpf_aerosol",     "fpf_loaded", "rpf_loaded",     "dpf_loaded",
                 "drug_count",       "n_fragments",     "dt_s",       "steps",          "particle_steps",
                 "end_time_s",       "first_contact_s", "end_reason", "embedded_count", "dt_min_s",
                 "dt_max_s"};
  res.data.push_back({o.af, o.fpf_aerosol, o.fpf_loaded, o.rpf, o.dpf, o.drug_count, o.fragments.size(), o.dt,
                      o.steps, o.particle_steps, o.end_time, o.first_contact, o.end_reason, o.embedded,
                      o.dt_min, o.dt_max});
  out.tables["impact_result"] = std::move(res);
  Rows fr;
  fr.columns = {"n", "d_v_um", "d_a_um", "fine_dv", "fine_da"};
  for (const auto& f : o.fragments)
    fr.data.push_back({f.n, f.d_v * 1e6, f.d_a * 1e6, f.fine_dv ? 1 : 0, f.fine_da ? 1 : 0});
  out.tables["impact_fragment"] = std::move(fr);
  Rows se;
  se.columns = {"t_s", "rpf", "dpf", "af"};
  for (const auto& p : o.series) se.data.push_back({p.t, p.rpf, p.dpf, p.af});
  out.tables["impact_series_row"] = std::move(se);
  return out;
}

}  // namespace

StageSpec coating_stage() {
  StageSpec s;
  s.name = "coating";
  s.version = "1";
  s.doc =
      "coat a carrier with drug particles by centripetal compaction and relax it (prerequisite of impact)";
  s.params = coating_param_specs();
  s.presets = Json{{"materials", material_presets()}};
  s.run = run_coating;
  return s;
}

StageSpec impact_stage() {
  StageSpec s;
  s.name = "impact";
  s.version = "3";  // 2: pinch rule; 3: adaptive time step by default (dt_rule)
  s.doc = "stage I: a drug-coated carrier hits a wall; residue, deposited and airborne (fine) drug fractions";
  s.params = impact_param_specs();
  s.presets = Json{{"materials", material_presets()}};
  s.tables = {
      {"impact_result",
       {col("aerosol_fraction", ColumnType::Real, "airborne drug / loaded drug (AF)"),
        col("fpf_aerosol", ColumnType::Real, "fine drug / airborne drug"),
        col("fpf_loaded", ColumnType::Real, "fine drug / loaded drug"),
        col("rpf_loaded", ColumnType::Real, "drug left on the carrier / loaded"),
        col("dpf_loaded", ColumnType::Real, "drug deposited on the wall / loaded"),
        col("drug_count", ColumnType::Integer, "drug particles loaded"),
        col("n_fragments", ColumnType::Integer, "airborne fragments"),
        col("dt_s", ColumnType::Real, "time step used (dt_rule adaptive: the mean, end_time_s / steps)"),
        col("steps", ColumnType::Integer, "time steps"),
        col("particle_steps", ColumnType::Real, "particles x steps"),
        col("end_time_s", ColumnType::Real, "simulated time at the end"),
        col("first_contact_s", ColumnType::Real, "time of first wall contact (-1 = none)"),
        col("end_reason", ColumnType::Text, "stable | max_time"),
        col("embedded_count", ColumnType::Integer,
            "drugs pressed into the wall by the carrier (pinch rule), counted as deposited"),
        col("dt_min_s", ColumnType::Real, "smallest time step taken"),
        col("dt_max_s", ColumnType::Real, "largest time step taken")},
       "one row per impact"},
      {"impact_fragment",
       {col("n", ColumnType::Integer, "primary drug particles in the fragment"),
        col("d_v_um", ColumnType::Real, "volume-equivalent diameter"),
        col("d_a_um", ColumnType::Real, "aerodynamic diameter (chi = 1)"),
        col("fine_dv", ColumnType::Integer, "1 if d_v < fine_size"),
        col("fine_da", ColumnType::Integer, "1 if d_a < fine_size")},
       "airborne fragments at the end of the impact"},
      {"impact_series_row",
       {col("t_s", ColumnType::Real, "time since launch"), col("rpf", ColumnType::Real, "residue fraction"),
        col("dpf", ColumnType::Real, "deposited fraction"), col("af", ColumnType::Real, "airborne fraction")},
       "fractions at every sample"},
  };
  s.views = {
      {"impact", "impact_result", impact_view_params(), true,
       "one row per impact with its parameters and cost"},
      {"fragment", "impact_fragment", impact_view_params(), false, "fragments of every impact"},
      {"impact_series", "impact_series_row", impact_view_params(), false, "time series of the fractions"}};
  s.prerequisite = Prerequisite{"coating", coating_params_from_impact};
  s.check = [](const Json& p, std::vector<Diagnostic>& problems) {
    const Json* eff = json_at(p, "effects");
    if (eff && eff->is_array()) {
      bool hertz = false, jkr = false;
      for (const auto& e : *eff) {
        hertz = hertz || e == "hertz";
        jkr = jkr || e == "jkr";
      }
      if (hertz && jkr)
        problems.push_back({"", 0, 0, "effects", "'hertz' and 'jkr' are alternative normal laws: name one"});
      if (!hertz && !jkr)
        problems.push_back({"", 0, 0, "effects", "an impact needs a normal law: add 'hertz' or 'jkr'"});
    }
    if (number_at(p, "max_time", 2e-3) < number_at(p, "end_window", 1e-4))
      problems.push_back(
          {"", 0, 0, "max_time", "max_time is shorter than end_window: the run could never end stable"});
  };
  s.run = run_impact_stage;
  return s;
}

}  // namespace dpiflow::impact
