// Reading the inhaler task's typed rows (docs/stage-contracts.md: inhaler_collision, inhaler_carrier) into
// carrier histories. Bad or missing data throws StageError naming the upstream task, table, row and column.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "engine/core/stage.hpp"
#include "stages/dispersion/join.hpp"

namespace dpiflow::dispersion {

struct InhalerData {
  std::string key;
  std::vector<CarrierHistory> carriers;      // every carrier of inhaler_carrier, sorted by id
  std::optional<double> carrier_diameter_m;  // params carrier.diameter (monodisperse runs)
  std::optional<double> inlet_velocity_m_s;  // params (or result) inlet_velocity, m/s
  std::optional<double> flow_rate_m3_s;      // params (or result) flow_rate, m^3/s
  std::size_t n_collision_rows = 0;
};

InhalerData read_inhaler(const UpstreamInput& inhaler);

// Index of a column in `rows`, or throws StageError naming the table and the columns it has.
std::size_t column_index(const Rows& rows, const std::string& table, const std::string& column,
                         const std::string& where);

}  // namespace dpiflow::dispersion
