#include "stages/dispersion/inhaler_input.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "engine/core/json_path.hpp"

namespace dpiflow::dispersion {
namespace {

struct Cell {
  const std::string& where;
  const std::string& table;
  std::size_t row;

  [[noreturn]] void fail(const std::string& column, const std::string& what) const {
    throw StageError("dispersion: " + where + " table " + table + " row " + std::to_string(row + 1) +
                     " column " + column + ": " + what);
  }
  const Json& get(const Json& r, std::size_t col, const std::string& column) const {
    if (!r.is_array() || col >= r.size()) fail(column, "row has " + std::to_string(r.size()) + " cells");
    return r[col];
  }
  double number(const Json& r, std::size_t col, const std::string& column) const {
    const Json& v = get(r, col, column);
    if (v.is_boolean()) return v.get<bool>() ? 1.0 : 0.0;
    if (!v.is_number()) fail(column, "expected a number, got " + v.dump());
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(column, "not finite");
    return x;
  }
  std::optional<double> optional_number(const Json& r, std::size_t col, const std::string& column) const {
    if (get(r, col, column).is_null()) return std::nullopt;
    return number(r, col, column);
  }
  std::int64_t integer(const Json& r, std::size_t col, const std::string& column) const {
    const Json& v = get(r, col, column);
    if (v.is_number_integer()) return v.get<std::int64_t>();
    const double x = number(r, col, column);
    if (x != std::floor(x)) fail(column, "expected an integer, got " + v.dump());
    return std::int64_t(x);
  }
  std::string text(const Json& r, std::size_t col, const std::string& column) const {
    const Json& v = get(r, col, column);
    if (!v.is_string()) fail(column, "expected text, got " + v.dump());
    return v.get<std::string>();
  }
};

}  // namespace

std::size_t column_index(const Rows& rows, const std::string& table, const std::string& column,
                         const std::string& where) {
  auto it = std::find(rows.columns.begin(), rows.columns.end(), column);
  if (it != rows.columns.end()) return std::size_t(it - rows.columns.begin());
  std::string have;
  for (const auto& c : rows.columns) have += (have.empty() ? "" : ", ") + c;
  throw StageError("dispersion: " + where + " table " + table + " has no column '" + column +
                   "' (columns: " + (have.empty() ? "none" : have) + ")");
}

InhalerData read_inhaler(const UpstreamInput& up) {
  InhalerData d;
  d.key = up.key;
  const std::string where = "upstream '" + up.name + "' (key " + up.key.substr(0, 12) + ")";
  d.carrier_diameter_m = number_at(up.params, "carrier.diameter");
  d.inlet_velocity_m_s = number_at(up.params, "inlet_velocity");
  if (!d.inlet_velocity_m_s) d.inlet_velocity_m_s = number_at(up.result, "inlet_velocity");
  d.flow_rate_m3_s = number_at(up.params, "flow_rate");
  if (!d.flow_rate_m3_s) d.flow_rate_m3_s = number_at(up.result, "flow_rate");

  auto ct = up.tables.find("inhaler_carrier");
  if (ct == up.tables.end())
    throw StageError(
        "dispersion: " + where +
        " has no table inhaler_carrier (needed to know every carrier and whether it was retained)");
  auto kt = up.tables.find("inhaler_collision");
  if (kt == up.tables.end()) throw StageError("dispersion: " + where + " has no table inhaler_collision");

  std::map<std::int64_t, CarrierHistory> carriers;
  {
    const Rows& rows = ct->second;
    const std::string table = "inhaler_carrier";
    const auto c_id = column_index(rows, table, "carrier", where);
    const auto c_d = column_index(rows, table, "carrier_diameter_um", where);
    const auto c_ret = column_index(rows, table, "retained", where);
    if (!rows.data.is_array())
      throw StageError("dispersion: " + where + " table " + table + ": rows not an array");
    for (std::size_t i = 0; i < rows.data.size(); ++i) {
      const Cell cell{where, table, i};
      const Json& r = rows.data[i];
      CarrierHistory h;
      h.id = cell.integer(r, c_id, "carrier");
      const auto dum = cell.optional_number(r, c_d, "carrier_diameter_um");
      if (dum)
        h.diameter_m = *dum * 1e-6;
      else if (d.carrier_diameter_m)
        h.diameter_m = *d.carrier_diameter_m;
      else
        cell.fail("carrier_diameter_um", "missing, and the inhaler params have no carrier.diameter");
      if (!(h.diameter_m > 0)) cell.fail("carrier_diameter_um", "must be positive");
      const double ret = cell.number(r, c_ret, "retained");
      if (ret != 0 && ret != 1) cell.fail("retained", "must be 0 or 1");
      h.retained = ret == 1;
      if (!carriers.emplace(h.id, h).second)
        cell.fail("carrier", "carrier " + std::to_string(h.id) + " twice");
    }
  }
  {
    const Rows& rows = kt->second;
    const std::string table = "inhaler_collision";
    const auto c_id = column_index(rows, table, "carrier", where);
    const auto c_k = column_index(rows, table, "k", where);
    const auto c_t = column_index(rows, table, "t_s", where);
    const auto c_p = column_index(rows, table, "partner", where);
    const auto c_v = column_index(rows, table, "impact_velocity_m_s", where);
    const auto c_a = column_index(rows, table, "impact_angle_deg", where);
    if (!rows.data.is_array())
      throw StageError("dispersion: " + where + " table " + table + ": rows not an array");
    d.n_collision_rows = rows.data.size();
    for (std::size_t i = 0; i < rows.data.size(); ++i) {
      const Cell cell{where, table, i};
      const Json& r = rows.data[i];
      const auto id = cell.integer(r, c_id, "carrier");
      auto it = carriers.find(id);
      if (it == carriers.end())
        cell.fail("carrier", "carrier " + std::to_string(id) + " is not in inhaler_carrier");
      Collision c;
      c.k = cell.integer(r, c_k, "k");
      c.t_s = cell.number(r, c_t, "t_s");
      const std::string partner = cell.text(r, c_p, "partner");
      if (partner != "wall" && partner != "carrier")
        cell.fail("partner", "expected 'wall' or 'carrier', got '" + partner + "'");
      c.wall = partner == "wall";
      c.v_m_s = cell.number(r, c_v, "impact_velocity_m_s");
      c.theta_deg = cell.number(r, c_a, "impact_angle_deg");
      if (c.v_m_s < 0) cell.fail("impact_velocity_m_s", "negative");
      // From the wall plane: 0 = grazing, 90 = normal. Anything else is not an impact angle in degrees (it
      // would otherwise be clamped into the surfaces' domain without a word).
      if (c.theta_deg < 0 || c.theta_deg > 90)
        cell.fail("impact_angle_deg",
                  "must be in [0, 90] deg (from the wall plane), got " + std::to_string(c.theta_deg));
      it->second.collisions.push_back(c);
    }
  }
  d.carriers.reserve(carriers.size());
  for (auto& [id, h] : carriers) d.carriers.push_back(std::move(h));
  return d;
}

}  // namespace dpiflow::dispersion
