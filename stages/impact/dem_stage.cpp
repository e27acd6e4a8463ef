// The generic `dem` stage: any small DEM scene (see docs/physics-stage1.md and dem_scene.hpp).
#include "stages/impact/dem_scene.hpp"
#include "stages/impact/impact_stages.hpp"

namespace dpiflow::impact {

StageSpec dem_stage() {
  StageSpec s;
  s.name = "dem";
  s.version = "1";
  s.doc = "a general DEM scene: particles listed or generated, walls, flow, effects, duration, outputs";
  s.params = dem_scene_param_specs();
  s.normalize = normalize_dem_scene;
  auto col = [](std::string n, ColumnType t, std::string d) {
    return ColumnSpec{std::move(n), t, std::move(d)};
  };
  s.tables = {{"dem_particle_row",
               {col("id", ColumnType::Integer, "particle index"), col("x_m", ColumnType::Real, ""),
                col("y_m", ColumnType::Real, ""), col("z_m", ColumnType::Real, ""),
                col("vx_m_s", ColumnType::Real, ""), col("vy_m_s", ColumnType::Real, ""),
                col("vz_m_s", ColumnType::Real, ""), col("wx_rad_s", ColumnType::Real, ""),
                col("wy_rad_s", ColumnType::Real, ""), col("wz_rad_s", ColumnType::Real, ""),
                col("diameter_m", ColumnType::Real, "")},
               "final state of every particle"},
              {"dem_contact_row",
               {col("i", ColumnType::Integer, "particle"),
                col("j", ColumnType::Integer, "partner particle, or -1-wall"),
                col("partner", ColumnType::Text, "particle | wall"), col("t_start_s", ColumnType::Real, ""),
                col("t_end_s", ColumnType::Real, ""), col("duration_s", ColumnType::Real, ""),
                col("peak_overlap_m", ColumnType::Real, ""),
                col("peak_force_n", ColumnType::Real, "peak normal force")},
               "history of every contact"}};
  s.views = {{"dem_particle", "dem_particle_row", {}, false, "final particle states of dem scenes"},
             {"dem_contact", "dem_contact_row", {}, false, "contact histories of dem scenes"}};
  s.run = run_dem_scene;
  return s;
}

}  // namespace dpiflow::impact
