// The report's own read-only connection to a store (SQLITE_OPEN_READONLY + PRAGMA query_only): it reads the
// public views, filtered by campaign through campaign_task, and never writes. Safe while a coordinator runs.
#pragma once
#include <sqlite3.h>
#include <functional>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "engine/core/json.hpp"

namespace dpiflow::store::report {

// Rows of one view for one campaign. Cells are Json null, integer, float or string.
struct ViewData {
  std::string name;
  bool exists = false;
  std::vector<std::string> columns;
  std::vector<std::vector<Json>> rows;

  bool empty() const { return rows.empty(); }
  int col(const std::string& column) const;  // -1 if the view has no such column
  bool has(const std::vector<std::string>& cols) const;
  // Cell as a number (NaN if null, text or absent column).
  double num(std::size_t row, int c) const {
    if (c < 0) return std::numeric_limits<double>::quiet_NaN();
    const Json& v = rows[row][std::size_t(c)];
    return v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
  }
  std::string text(std::size_t row, int c) const;  // "" if null; numbers formatted
};

class ReportDb {
 public:
  // Throws ReportError if the file does not exist or is not a dpiflow store.
  explicit ReportDb(const std::string& path);
  ~ReportDb();
  ReportDb(const ReportDb&) = delete;
  ReportDb& operator=(const ReportDb&) = delete;

  std::vector<std::string> campaigns();
  std::vector<std::string> views();  // every view in the file, sorted
  // The campaign's rows of a view; with `columns`, only those of them the view has (a large view such as
  // `collision` is loaded with the few columns the plots need).
  ViewData view(const std::string& name, const std::string& campaign,
                const std::vector<std::string>& columns = {});
  // The campaign's rows of a view written as CSV to `path` row by row (memory does not grow with the view:
  // a campaign's collision log has millions of rows). Written to PATH.tmp and renamed. Returns the row count.
  std::size_t write_view_csv(const std::string& name, const std::string& campaign, const std::string& path);
  // Generic read: rows of a SELECT with text parameters.
  std::vector<std::vector<Json>> select(const std::string& sql, const std::vector<std::string>& params,
                                        std::vector<std::string>* columns = nullptr);
  // The same, one row at a time: `row` gets the statement positioned on it (columns set before the first).
  void for_each_row(const std::string& sql, const std::vector<std::string>& params,
                    std::vector<std::string>* columns, const std::function<void(sqlite3_stmt*)>& row);

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

}  // namespace dpiflow::store::report
