#include "store/report/report_db.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "store/report/csv.hpp"
#include "store/report/report_error.hpp"

namespace dpiflow::store::report {
namespace {

std::string quote_ident(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// The rows of view `name` whose task is in the campaign bound as ?1, columns `cols` (of alias v).
std::string campaign_rows_sql(const std::string& name, const std::string& cols) {
  return "SELECT " + cols + " FROM " + quote_ident(name) +
         " v WHERE v.\"key\" IN (SELECT ct.\"key\" FROM campaign_task ct WHERE ct.campaign = ?1)";
}

Json cell(sqlite3_stmt* st, int c) {
  switch (sqlite3_column_type(st, c)) {
    case SQLITE_INTEGER:
      return Json(std::int64_t(sqlite3_column_int64(st, c)));
    case SQLITE_FLOAT:
      return Json(sqlite3_column_double(st, c));
    case SQLITE_NULL:
      return Json(nullptr);
    default: {
      const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(st, c));
      return Json(std::string(t ? t : "", std::size_t(sqlite3_column_bytes(st, c))));
    }
  }
}

}  // namespace

int ViewData::col(const std::string& column) const {
  auto it = std::find(columns.begin(), columns.end(), column);
  return it == columns.end() ? -1 : int(it - columns.begin());
}

bool ViewData::has(const std::vector<std::string>& cols) const {
  for (const auto& c : cols)
    if (col(c) < 0) return false;
  return true;
}

std::string ViewData::text(std::size_t row, int c) const {
  if (c < 0) return "";
  const Json& v = rows[row][std::size_t(c)];
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
  return buf;
}

ReportDb::ReportDb(const std::string& path) : path_(path) {
  if (!std::filesystem::exists(path)) throw ReportError("no store at " + path);
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw ReportError("cannot open store " + path + " read-only: " + msg);
  }
  sqlite3_busy_timeout(db_, 5000);
  select("PRAGMA query_only = 1", {});
  const auto t = select(
      "SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name IN ('campaign_task', "
      "'task', 'campaign')",
      {});
  if (t.empty() || t[0][0].get<std::int64_t>() != 3)
    throw ReportError(path + " is not a dpiflow store (no campaign, task and campaign_task tables)");
}

ReportDb::~ReportDb() {
  sqlite3_close(db_);
}

std::vector<std::vector<Json>> ReportDb::select(const std::string& sql,
                                                const std::vector<std::string>& params,
                                                std::vector<std::string>* columns) {
  std::vector<std::vector<Json>> rows;
  for_each_row(sql, params, columns, [&](sqlite3_stmt* st) {
    std::vector<Json> row;
    const int n = sqlite3_column_count(st);
    row.reserve(std::size_t(n));
    for (int c = 0; c < n; ++c) row.push_back(cell(st, c));
    rows.push_back(std::move(row));
  });
  return rows;
}

void ReportDb::for_each_row(const std::string& sql, const std::vector<std::string>& params,
                            std::vector<std::string>* columns,
                            const std::function<void(sqlite3_stmt*)>& row) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
    std::string msg = sqlite3_errmsg(db_);
    sqlite3_finalize(st);
    throw ReportError("store " + path_ + ": " + msg + " in: " + sql);
  }
  for (std::size_t i = 0; i < params.size(); ++i)
    sqlite3_bind_text(st, int(i + 1), params[i].c_str(), int(params[i].size()), SQLITE_TRANSIENT);
  if (columns) {
    columns->clear();
    for (int c = 0; c < sqlite3_column_count(st); ++c) columns->push_back(sqlite3_column_name(st, c));
  }
  int rc;
  try {
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) row(st);
  } catch (...) {
    sqlite3_finalize(st);
    throw;
  }
  if (rc != SQLITE_DONE) {
    std::string msg = sqlite3_errmsg(db_);
    sqlite3_finalize(st);
    throw ReportError("store " + path_ + ": " + msg + " in: " + sql);
  }
  sqlite3_finalize(st);
}

std::vector<std::string> ReportDb::campaigns() {
  std::vector<std::string> out;
  for (const auto& r : select("SELECT name FROM campaign ORDER BY name", {}))
    out.push_back(r[0].get<std::string>());
  return out;
}

std::vector<std::string> ReportDb::views() {
  std::vector<std::string> out;
  for (const auto& r : select("SELECT name FROM sqlite_schema WHERE type = 'view' ORDER BY name", {}))
    out.push_back(r[0].get<std::string>());
  return out;
}

ViewData ReportDb::view(const std::string& name, const std::string& campaign,
                        const std::vector<std::string>& columns) {
  ViewData v;
  v.name = name;
  const auto all = views();
  if (std::find(all.begin(), all.end(), name) == all.end()) return v;
  v.exists = true;
  std::string cols = "v.*";
  if (!columns.empty()) {
    std::vector<std::string> have;
    select("SELECT v.* FROM " + quote_ident(name) + " v LIMIT 0", {}, &have);
    cols.clear();
    for (const auto& c : columns)
      if (std::find(have.begin(), have.end(), c) != have.end())
        cols += (cols.empty() ? "v." : ", v.") + quote_ident(c);
    if (cols.empty()) cols = "v.*";
  }
  v.rows = select(campaign_rows_sql(name, cols), {campaign}, &v.columns);
  return v;
}

std::size_t ReportDb::write_view_csv(const std::string& name, const std::string& campaign,
                                     const std::string& path) {
  const std::string tmp = path + ".tmp";
  std::ofstream out(tmp, std::ios::binary);
  if (!out) throw ReportError("cannot write " + tmp);
  std::vector<std::string> columns;
  std::size_t n = 0;
  std::string line;
  bool header = false;
  try {
    for_each_row(campaign_rows_sql(name, "v.*"), {campaign}, &columns, [&](sqlite3_stmt* st) {
      if (!header) {
        out << csv_header(columns);
        header = true;
      }
      line.clear();
      const int nc = sqlite3_column_count(st);
      for (int c = 0; c < nc; ++c) {
        if (c) line += ',';
        line += csv_field(cell(st, c));
      }
      line += '\n';
      out << line;
      if (++n % 65536 == 0 && !out) throw ReportError("cannot write " + tmp);
    });
    if (!header) out << csv_header(columns);
    out.flush();
    if (!out) throw ReportError("cannot write " + tmp);
    out.close();
  } catch (...) {
    out.close();
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);  // no half-written table left behind
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw ReportError("cannot write " + path + ": " + ec.message());
  return n;
}

}  // namespace dpiflow::store::report
