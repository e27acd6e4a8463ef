#include "store/report/csv.hpp"

#include <cstdio>

namespace dpiflow::store::report {

std::string csv_field(const Json& cell) {
  if (cell.is_null()) return "";
  if (cell.is_number_integer()) return std::to_string(cell.get<std::int64_t>());
  if (cell.is_number()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", cell.get<double>());
    return buf;
  }
  const std::string s = cell.is_string() ? cell.get<std::string>() : cell.dump();
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string csv_header(const std::vector<std::string>& columns) {
  std::string out;
  for (std::size_t c = 0; c < columns.size(); ++c) out += (c ? "," : "") + csv_field(Json(columns[c]));
  return out + "\n";
}

}  // namespace dpiflow::store::report
