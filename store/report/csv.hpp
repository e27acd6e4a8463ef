// CSV (RFC 4180) fields of a view's rows (ReportDb::write_view_csv writes the rows): reals with 17
// significant digits (they read back exactly), NULL as an empty field, text quoted when it holds a comma,
// quote or line break.
#pragma once
#include <string>
#include <vector>

#include "engine/core/json.hpp"

namespace dpiflow::store::report {

std::string csv_field(const Json& cell);
std::string csv_header(const std::vector<std::string>& columns);  // the first line, with its newline

}  // namespace dpiflow::store::report
