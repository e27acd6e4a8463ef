#include "store/query.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <ostream>
#include <set>
#include <sstream>

#include "engine/core/registry.hpp"
#include "store/sqlite.hpp"

namespace fs = std::filesystem;

namespace dpiflow::store {
namespace {

std::string trim(const std::string& s) {
  auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string lower(std::string s) {
  for (auto& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string list(const std::vector<std::string>& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + v[i];
  return out;
}

std::string unknown(const std::string& what, const std::string& name, const std::vector<std::string>& known) {
  std::string msg = "unknown " + what + " '" + name + "'";
  auto hint = nearest(name, known);
  if (!hint.empty()) msg += " (did you mean '" + hint + "'?)";
  msg += "; known: " + (known.empty() ? std::string("none") : list(known));
  return msg;
}

// Pragmas `dpiflow sql` may read. Without an argument a pragma only reports; these take an argument that
// names what to report on, not a new value.
const std::set<std::string>& pragmas_without_arg() {
  static const std::set<std::string> s = {
      "application_id",  "user_version",   "schema_version",  "data_version", "page_count",
      "page_size",       "freelist_count", "journal_mode",    "foreign_keys", "encoding",
      "compile_options", "database_list",  "function_list",   "pragma_list",  "module_list",
      "collation_list",  "table_list",     "integrity_check", "quick_check",  "foreign_key_check",
      "auto_vacuum",     "synchronous",    "query_only",      "busy_timeout"};
  return s;
}
const std::set<std::string>& pragmas_with_arg() {
  static const std::set<std::string> s = {
      "table_info",       "table_xinfo",     "index_list",  "index_info",        "index_xinfo",
      "foreign_key_list", "integrity_check", "quick_check", "foreign_key_check", "table_list"};
  return s;
}

}  // namespace

// ---- where expressions ------------------------------------------------------------------------------------
WhereTerm parse_where(const std::string& expr) {
  const std::string e = trim(expr);
  auto bad = [&](const std::string& why) {
    return QueryError("--where '" + expr + "': " + why +
                      " (expected: COLUMN OP VALUE, OP one of = != < <= > >= ~)");
  };
  std::size_t i = 0;
  while (i < e.size() && (std::isalnum(static_cast<unsigned char>(e[i])) || e[i] == '_')) ++i;
  WhereTerm t;
  t.column = e.substr(0, i);
  if (t.column.empty()) throw bad("no column name");
  while (i < e.size() && e[i] == ' ') ++i;
  static const char* ops[] = {"<=", ">=", "!=", "=", "<", ">", "~"};
  for (const char* op : ops)
    if (e.compare(i, std::strlen(op), op) == 0) {
      t.op = op;
      break;
    }
  if (t.op.empty()) throw bad("no operator after '" + t.column + "'");
  std::string v = trim(e.substr(i + t.op.size()));
  if (v.empty()) throw bad("no value");
  if (std::string("=<>!~").find(v[0]) != std::string::npos)
    throw bad("value starts with an operator character (quote it to compare with such text)");
  // one condition per --where: a second one written into the value would silently compare as text
  const std::string lv = " " + lower(v) + " ";
  const bool quoted = v.size() >= 2 && (v.front() == '\'' || v.front() == '"') && v.back() == v.front();
  if ((v.front() == '\'' || v.front() == '"') && !quoted)
    throw bad(
        "the value opens a quote it does not close at its end; one condition per --where (repeat "
        "--where to combine conditions with AND)");
  if (!quoted && (lv.find(" and ") != std::string::npos || lv.find(" or ") != std::string::npos))
    throw bad(
        "one condition per --where: repeat --where to combine conditions with AND (quote the value to "
        "compare with text that contains 'and' or 'or')");
  if (quoted) {
    t.value = v.substr(1, v.size() - 2);  // quoted: always text
  } else if (lower(v) == "null") {
    if (t.op != "=" && t.op != "!=") throw bad("null compares only with = or !=");
    t.value = nullptr;
  } else {
    char* end = nullptr;
    errno = 0;
    long long ll = std::strtoll(v.c_str(), &end, 10);
    if (end && *end == '\0' && errno == 0) {
      t.value = std::int64_t(ll);
    } else {
      double d = std::strtod(v.c_str(), &end);
      if (end && *end == '\0' && std::isfinite(d))
        t.value = d;
      else
        t.value = v;  // a bare word: text
    }
  }
  return t;
}

// ---- Reader -----------------------------------------------------------------------------------------------
Reader::Reader(const std::string& store_path) : path_(store_path) {
  try {
    db_ = sql::open_reader(store_path);
  } catch (const StoreUnusable&) {
    throw;
  } catch (const StoreError& e) {
    throw QueryError(e.what());
  }
  (void)db_->scalar("SELECT count(*) FROM sqlite_schema");  // load the schema before the authorizer watches
  sqlite3_set_authorizer(db_->raw(), &Reader::authorize, this);
}

Reader::~Reader() = default;

void Reader::set_time_limit(double seconds, const std::string& hint) {
  limit_s_ = seconds > 0 ? seconds : 0;
  limit_hint_ = hint;
  // Every 1000 virtual machine instructions: microseconds apart, so a statement stops at once at its limit.
  sqlite3_progress_handler(db_->raw(), 1000, limit_s_ > 0 ? &Reader::progress : nullptr, this);
}

int Reader::progress(void* self) {
  auto* r = static_cast<Reader*>(self);
  if (std::chrono::steady_clock::now() < r->deadline_) return 0;
  r->timed_out_ = true;
  return 1;  // interrupts the statement (SQLITE_INTERRUPT)
}

void Reader::fail_step(const char* what) {
  if (timed_out_) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", limit_s_);
    throw QueryError(std::string("the statement was stopped at the time limit of ") + buf + " s" +
                     (limit_hint_.empty() ? "" : " (" + limit_hint_ + ")"));
  }
  if (!denied_.empty()) throw QueryError("refused: " + denied_ + ": dpiflow sql is read-only");
  throw QueryError(std::string(what) + sqlite3_errmsg(db_->raw()));
}

int Reader::authorize(void* self, int action, const char* a1, const char* a2, const char*, const char*) {
  auto* r = static_cast<Reader*>(self);
  switch (action) {
    case SQLITE_SELECT:
    case SQLITE_READ:
    case SQLITE_FUNCTION:
    case SQLITE_RECURSIVE:
      return SQLITE_OK;
    case SQLITE_PRAGMA: {
      const std::string name = lower(a1 ? a1 : "");
      if (!a2 && pragmas_without_arg().count(name)) return SQLITE_OK;
      if (a2 && pragmas_with_arg().count(name)) return SQLITE_OK;
      r->denied_ = a2 ? "PRAGMA " + name + " with a value (pragma changes are refused)"
                      : "PRAGMA " + name + " (only reporting pragmas are allowed)";
      return SQLITE_DENY;
    }
    case SQLITE_ATTACH:
      r->denied_ = "ATTACH";
      return SQLITE_DENY;
    case SQLITE_DETACH:
      r->denied_ = "DETACH";
      return SQLITE_DENY;
    case SQLITE_INSERT:
      r->denied_ = std::string("INSERT into ") + (a1 ? a1 : "?");
      return SQLITE_DENY;
    case SQLITE_UPDATE:
      // SQLite reports its own (re)load of the schema as an UPDATE of sqlite_master: allow that one. A user's
      // UPDATE of it is still refused (sqlite3_stmt_readonly, query_only and the read-only connection).
      if (a1 && (std::strcmp(a1, "sqlite_master") == 0 || std::strcmp(a1, "sqlite_temp_master") == 0))
        return SQLITE_OK;
      r->denied_ = std::string("UPDATE of ") + (a1 ? a1 : "?");
      return SQLITE_DENY;
    case SQLITE_DELETE:
      r->denied_ = std::string("DELETE from ") + (a1 ? a1 : "?");
      return SQLITE_DENY;
    case SQLITE_TRANSACTION:
      r->denied_ = "a transaction statement";
      return SQLITE_DENY;
    default:
      r->denied_ = "a statement that changes the store (action " + std::to_string(action) + ")";
      return SQLITE_DENY;
  }
}

namespace {
// Collects a query's rows into a Table.
struct Collect : RowSink {
  Table t;
  void columns(const std::vector<std::string>& names) override { t.columns = names; }
  void row(const std::vector<Json>& cells) override { t.rows.push_back(cells); }
};
}  // namespace

Table Reader::run(const std::string& text, const std::vector<Json>& params) {
  Collect c;
  run(text, params, c);
  return std::move(c.t);
}

void Reader::run(const std::string& text, const std::vector<Json>& params, RowSink& sink) {
  denied_.clear();
  timed_out_ = false;
  // at most a year ahead: a larger (or infinite) limit would overflow the clock's integer nanoseconds
  const double ahead_s = std::min(limit_s_, 365.0 * 86400);
  deadline_ =
      std::chrono::steady_clock::now() +
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(ahead_s));
  sqlite3_stmt* raw = nullptr;
  const char* tail = nullptr;
  int rc = sqlite3_prepare_v2(db_->raw(), text.c_str(), int(text.size()), &raw, &tail);
  std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> stmt(raw, sqlite3_finalize);
  if (rc != SQLITE_OK) fail_step("SQL error: ");
  if (!raw) throw QueryError("empty SQL statement");
  if (tail && *tail) {
    sqlite3_stmt* next = nullptr;
    int rc2 = sqlite3_prepare_v2(db_->raw(), tail, -1, &next, nullptr);
    sqlite3_finalize(next);
    if (rc2 != SQLITE_OK || next) throw QueryError("refused: more than one SQL statement (give exactly one)");
  }
  if (!sqlite3_stmt_readonly(raw)) throw QueryError("refused: the statement is not read-only");
  for (std::size_t i = 0; i < params.size(); ++i) {
    const int k = int(i) + 1;
    const Json& v = params[i];
    int brc;
    if (v.is_null())
      brc = sqlite3_bind_null(raw, k);
    else if (v.is_number_integer())
      brc = sqlite3_bind_int64(raw, k, v.get<std::int64_t>());
    else if (v.is_number())
      brc = sqlite3_bind_double(raw, k, v.get<double>());
    else {
      auto s = v.is_string() ? v.get<std::string>() : v.dump();
      brc = sqlite3_bind_text64(raw, k, s.data(), s.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
    }
    if (brc != SQLITE_OK) throw QueryError("cannot bind parameter " + std::to_string(k));
  }
  const int n = sqlite3_column_count(raw);
  {
    std::vector<std::string> names;
    for (int c = 0; c < n; ++c) names.push_back(sqlite3_column_name(raw, c));
    sink.columns(names);
  }
  std::vector<Json> row;
  row.reserve(std::size_t(n));
  for (;;) {
    rc = sqlite3_step(raw);
    if (rc == SQLITE_DONE) break;
    if (rc != SQLITE_ROW) fail_step("SQL error: ");
    row.clear();
    for (int c = 0; c < n; ++c) {
      switch (sqlite3_column_type(raw, c)) {
        case SQLITE_INTEGER:
          row.emplace_back(std::int64_t(sqlite3_column_int64(raw, c)));
          break;
        case SQLITE_FLOAT:
          row.emplace_back(sqlite3_column_double(raw, c));
          break;
        case SQLITE_NULL:
          row.emplace_back(nullptr);
          break;
        default: {
          const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(raw, c));
          row.emplace_back(std::string(p ? p : "", std::size_t(sqlite3_column_bytes(raw, c))));
        }
      }
    }
    sink.row(row);
  }
}

std::vector<std::string> Reader::views() {
  auto t = run("SELECT name FROM sqlite_schema WHERE type = 'view' ORDER BY name", {});
  std::vector<std::string> out;
  for (auto& r : t.rows) out.push_back(r[0].get<std::string>());
  return out;
}

std::vector<std::string> Reader::columns_of(const std::string& view) {
  auto known = views();
  if (std::find(known.begin(), known.end(), view) == known.end())
    throw QueryError(unknown("view", view, known));
  auto t = run("SELECT name FROM pragma_table_info(?) ORDER BY cid", {Json(view)});
  std::vector<std::string> out;
  for (auto& r : t.rows) out.push_back(r[0].get<std::string>());
  return out;
}

Table Reader::query(const ViewQuery& q) {
  Collect c;
  query(q, c);
  return std::move(c.t);
}

void Reader::query(const ViewQuery& q, RowSink& sink) {
  std::vector<Json> params;
  const std::string text = view_sql(q, params);
  run(text, params, sink);
}

std::string Reader::view_sql(const ViewQuery& q, std::vector<Json>& params) {
  const auto cols = columns_of(q.view);
  auto check_col = [&](const std::string& c, const char* where) {
    if (std::find(cols.begin(), cols.end(), c) == cols.end())
      throw QueryError(std::string(where) + ": " + unknown("column", c, cols) + " of view " + q.view);
  };
  std::string sel;
  if (q.columns.empty()) {
    sel = "*";
  } else {
    for (const auto& c : q.columns) {
      check_col(c, "--columns");
      sel += (sel.empty() ? "" : ", ") + sql::quote_ident(c);
    }
  }
  std::string text = "SELECT " + sel + " FROM " + sql::quote_ident(q.view);
  std::vector<std::string> conds;
  for (const auto& w : q.where) {
    auto t = parse_where(w);
    check_col(t.column, "--where");
    const auto col = sql::quote_ident(t.column);
    if (t.value.is_null()) {
      conds.push_back(col + (t.op == "=" ? " IS NULL" : " IS NOT NULL"));
      continue;
    }
    conds.push_back(col + " " + (t.op == "~" ? std::string("LIKE") : t.op) + " ?");
    params.push_back(t.value);
  }
  if (!q.campaign.empty()) {
    if (std::find(cols.begin(), cols.end(), "key") == cols.end())
      throw QueryError("--campaign: view " + q.view + " has no key column");
    auto known = run("SELECT name FROM campaign ORDER BY name", {});
    bool found = false;
    std::vector<std::string> names;
    for (auto& r : known.rows) {
      names.push_back(r[0].get<std::string>());
      if (names.back() == q.campaign) found = true;
    }
    if (!found) throw QueryError("--campaign: " + unknown("campaign", q.campaign, names));
    conds.push_back("\"key\" IN (SELECT key FROM campaign_task WHERE campaign = ?)");
    params.push_back(q.campaign);
  }
  for (std::size_t i = 0; i < conds.size(); ++i) text += (i ? " AND " : " WHERE ") + conds[i];
  std::string order;
  for (const auto& o : q.order) {
    std::istringstream in(o);
    std::string c, dir, extra;
    in >> c >> dir >> extra;
    if (c.empty()) throw QueryError("--order: empty column");
    check_col(c, "--order");
    dir = lower(dir);
    if (!(dir.empty() || dir == "asc" || dir == "desc") || !extra.empty())
      throw QueryError("--order '" + o + "': expected COLUMN [asc|desc]");
    order += (order.empty() ? "" : ", ") + sql::quote_ident(c) + (dir == "desc" ? " DESC" : "");
  }
  if (!order.empty()) text += " ORDER BY " + order;
  if (q.limit) {
    if (*q.limit < 0) throw QueryError("--limit must not be negative");
    text += " LIMIT ?";
    params.push_back(*q.limit);
  }
  return text;
}

Table Reader::sql(const std::string& text) {
  return run(text, {});
}

void Reader::sql(const std::string& text, RowSink& sink) {
  run(text, {}, sink);
}

Json Reader::summary() {
  Json s;
  s["schema_version"] = run("PRAGMA user_version", {}).rows.at(0).at(0);
  for (const char* t : {"campaign", "task", "result", "attempt", "artefact"})
    s[t] = run(std::string("SELECT count(*) FROM ") + t, {}).rows.at(0).at(0);
  return s;
}

Json Reader::show(const std::string& key_prefix) {
  const std::string p = lower(trim(key_prefix));
  if (p.empty() || p.find_first_not_of("0123456789abcdef") != std::string::npos)
    throw QueryError("'" + key_prefix + "' is not a task key (hex digits) or a prefix of one");
  auto found =
      run("SELECT key FROM task WHERE key >= ?1 AND key < ?1 || 'g' ORDER BY key LIMIT 6", {Json(p)});
  if (found.rows.empty())
    throw QueryError("no task with key " + p + (p.size() < 64 ? "..." : "") + " in " + path_);
  if (found.rows.size() > 1) {
    std::string msg = "key prefix '" + p + "' is ambiguous:";
    for (auto& r : found.rows) msg += " " + r[0].get<std::string>().substr(0, 16);
    throw QueryError(msg + (found.rows.size() > 5 ? " ..." : "") + "; give more digits");
  }
  const std::string key = found.rows[0][0].get<std::string>();
  Json doc;
  auto task = run("SELECT stage, version, params, created FROM task WHERE key = ?", {Json(key)});
  const auto& tr = task.rows.at(0);
  doc["key"] = key;
  doc["stage"] = tr[0];
  doc["version"] = tr[1];
  doc["params"] = Json::parse(tr[2].get<std::string>());
  doc["created"] = tr[3];
  doc["campaigns"] = Json::array();
  for (auto& r :
       run("SELECT campaign, name, labels FROM campaign_task WHERE key = ? ORDER BY campaign", {Json(key)})
           .rows)
    doc["campaigns"].push_back(
        {{"campaign", r[0]}, {"name", r[1]}, {"labels", Json::parse(r[2].get<std::string>())}});
  doc["upstream"] = Json::array();
  for (auto& r :
       run("SELECT i.ordinal, i.name, i.upstream_key, t.stage, (SELECT count(*) FROM result WHERE "
           "result.key = i.upstream_key) FROM task_input i LEFT JOIN task t ON t.key = i.upstream_key "
           "WHERE i.key = ? ORDER BY i.ordinal",
           {Json(key)})
           .rows)
    doc["upstream"].push_back(
        {{"ordinal", r[0]}, {"name", r[1]}, {"key", r[2]}, {"stage", r[3]}, {"done", r[4] == 1}});
  doc["downstream"] = Json::array();
  for (auto& r : run("SELECT DISTINCT i.key, t.stage FROM task_input i JOIN task t ON t.key = i.key "
                     "WHERE i.upstream_key = ? ORDER BY i.key",
                     {Json(key)})
                     .rows)
    doc["downstream"].push_back({{"key", r[0]}, {"stage", r[1]}});
  doc["attempts"] = Json::array();
  auto at =
      run("SELECT id, executor, host, job_id, start, \"end\", status, error, wall_s, cpu_s, peak_rss_mb, "
          "dpiflow_version, stage_version, warnings FROM attempt WHERE key = ? ORDER BY id",
          {Json(key)});
  for (auto& r : at.rows) {
    Json a;
    for (std::size_t c = 0; c < at.columns.size(); ++c) a[at.columns[c]] = r[c];
    a["warnings"] = Json::parse(r.back().get<std::string>());
    doc["attempts"].push_back(a);
  }
  auto res = run("SELECT result, attempt, created, inputs FROM result WHERE key = ?", {Json(key)});
  if (res.rows.empty()) {
    doc["result"] = nullptr;
  } else {
    doc["result"] = Json::parse(res.rows[0][0].get<std::string>());
    doc["result_attempt"] = res.rows[0][1];
    doc["result_created"] = res.rows[0][2];
    const Json& inputs = res.rows[0][3];  // a partial result's inputs (docs/canonical-form.md)
    doc["result_inputs"] = inputs.is_string() ? Json::parse(inputs.get<std::string>()) : Json(nullptr);
  }
  doc["rows"] = Json::object();
  for (auto& r : run("SELECT name FROM typed_table WHERE stage = ? ORDER BY name", {tr[0]}).rows) {
    const auto name = r[0].get<std::string>();
    doc["rows"][name] =
        run("SELECT count(*) FROM " + sql::quote_ident(name) + " WHERE \"key\" = ?", {Json(key)})
            .rows.at(0)
            .at(0);
  }
  auto art = run("SELECT path FROM artefact WHERE key = ?", {Json(key)});
  if (art.rows.empty()) {
    doc["artefacts"] = nullptr;
  } else {
    const fs::path dir = fs::path(path_ + ".artefacts") / art.rows[0][0].get<std::string>();
    Json files = Json::array();
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec))
      if (it->is_regular_file(ec))
        files.push_back({{"path", fs::relative(it->path(), dir, ec).string()}, {"bytes", it->file_size(ec)}});
    std::sort(files.begin(), files.end(), [](const Json& a, const Json& b) { return a["path"] < b["path"]; });
    doc["artefacts"] = {{"dir", dir.string()}, {"files", files}};
  }
  return doc;
}

// ---- output formats ---------------------------------------------------------------------------------------
Format parse_format(const std::string& s) {
  if (s == "table") return Format::Table;
  if (s == "csv") return Format::Csv;
  if (s == "json") return Format::Json;
  throw QueryError("unknown format '" + s + "' (table, csv or json)");
}

namespace {

std::string table_text(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
    return buf;
  }
  return v.dump();
}

std::string csv_text(const Json& v) {
  if (v.is_null()) return "";
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();  // dump: shortest round-trip number
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

}  // namespace

// One row of the json format: the object write_table's array holds, as nlohmann's dump(1) indents it there.
static std::string json_row(const std::vector<std::string>& columns, const std::vector<Json>& r) {
  // ordered_json keeps the columns in the query's order.
  using OJson = nlohmann::ordered_json;
  auto scalar = [](const Json& v) -> OJson {
    if (v.is_null()) return OJson(nullptr);
    if (v.is_number_integer()) return OJson(v.get<std::int64_t>());
    if (v.is_number()) return OJson(v.get<double>());
    if (v.is_string()) return OJson(v.get<std::string>());
    return OJson::parse(v.dump());
  };
  OJson o = OJson::object();
  for (std::size_t c = 0; c < columns.size(); ++c) o[columns[c]] = scalar(r[c]);
  std::string text = o.dump(1), out = " ";
  out.reserve(text.size() + 32);
  for (char ch : text) {  // one more level of indentation (no raw newline inside a dumped string)
    out += ch;
    if (ch == '\n') out += ' ';
  }
  return out;
}

void TableWriter::columns(const std::vector<std::string>& names) {
  t_.columns = names;
  if (f_ == Format::Csv) {
    for (std::size_t c = 0; c < names.size(); ++c) out_ << (c ? "," : "") << csv_text(names[c]);
    out_ << "\r\n";
  }
}

void TableWriter::row(const std::vector<Json>& cells) {
  if (f_ == Format::Csv) {
    for (std::size_t c = 0; c < cells.size(); ++c) out_ << (c ? "," : "") << csv_text(cells[c]);
    out_ << "\r\n";
  } else if (f_ == Format::Json) {
    out_ << (n_ ? ",\n" : "[\n") << json_row(t_.columns, cells);
  } else {
    t_.rows.push_back(cells);
  }
  ++n_;
}

void TableWriter::finish() {
  if (f_ == Format::Csv) return;
  if (f_ == Format::Json) {
    out_ << (n_ ? "\n]\n" : "[]\n");
    return;
  }
  write_table(t_, f_, out_);
}

void write_table(const Table& t, Format f, std::ostream& out) {
  if (f != Format::Table) {
    TableWriter w(f, out);
    w.columns(t.columns);
    for (const auto& r : t.rows) w.row(r);
    w.finish();
    return;
  }
  std::vector<std::size_t> w(t.columns.size());
  std::vector<std::vector<std::string>> cells;
  for (std::size_t c = 0; c < t.columns.size(); ++c) w[c] = t.columns[c].size();
  for (const auto& r : t.rows) {
    std::vector<std::string> line;
    for (std::size_t c = 0; c < r.size(); ++c) {
      line.push_back(table_text(r[c]));
      w[c] = std::max(w[c], line.back().size());
    }
    cells.push_back(std::move(line));
  }
  auto pad = [&](const std::string& s, std::size_t width, bool right) {
    std::string fill(width > s.size() ? width - s.size() : 0, ' ');
    return right ? fill + s : s + fill;
  };
  for (std::size_t c = 0; c < t.columns.size(); ++c) out << (c ? "  " : "") << pad(t.columns[c], w[c], false);
  out << "\n";
  for (std::size_t c = 0; c < t.columns.size(); ++c) out << (c ? "  " : "") << std::string(w[c], '-');
  out << "\n";
  for (std::size_t i = 0; i < cells.size(); ++i) {
    for (std::size_t c = 0; c < cells[i].size(); ++c)
      out << (c ? "  " : "") << pad(cells[i][c], w[c], t.rows[i][c].is_number());
    out << "\n";
  }
  out << "(" << t.rows.size() << " row" << (t.rows.size() == 1 ? "" : "s") << ")\n";
}

void write_file_atomic(const std::string& path, const std::string& content) {
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string tmpl = (dir / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  int fd = mkstemp(name.data());
  if (fd < 0) throw QueryError("cannot write " + path + ": " + std::strerror(errno));
  const std::string tmp(name.data());
  std::size_t off = 0;
  while (off < content.size()) {
    ssize_t n = ::write(fd, content.data() + off, content.size() - off);
    if (n < 0) {
      if (errno == EINTR) continue;
      int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw QueryError("cannot write " + path + ": " + std::strerror(err));
    }
    off += std::size_t(n);
  }
  if (fchmod(fd, 0644) != 0) {  // keep the mkstemp mode (0600) then
  }
  if (fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw QueryError("cannot write " + path + ": " + std::strerror(errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    int err = errno;
    ::unlink(tmp.c_str());
    throw QueryError("cannot write " + path + ": " + std::strerror(err));
  }
}

}  // namespace dpiflow::store
