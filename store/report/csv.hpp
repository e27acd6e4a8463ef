// CSV (RFC 4180) of a view's rows: header line, reals with 17 significant digits (they read back exactly),
// NULL as an empty field, text quoted when it holds a comma, quote or line break.
#pragma once
#include <string>

#include "store/report/report_db.hpp"

namespace dpiflow::store::report {

std::string to_csv(const ViewData& v);
std::string csv_field(const Json& cell);
std::string csv_header(const std::vector<std::string>& columns);  // the first line, with its newline

}  // namespace dpiflow::store::report
