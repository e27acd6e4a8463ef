// Schema: the migration steps (PRAGMA user_version) and the per-stage typed tables and views.
#include <chrono>
#include <cstdio>
#include <set>

#include "store/store_impl.hpp"

namespace dpiflow::store {
namespace {

// Step i brings user_version from i to i+1. Never edit a released step: append a new one.
const std::vector<std::string>& migrations() {
  static const std::vector<std::string> steps = {
      // 1: the core schema.
      R"sql(
CREATE TABLE campaign (
  name          TEXT PRIMARY KEY,
  workflow_file TEXT NOT NULL,
  created       REAL NOT NULL,
  last_run      REAL NOT NULL
) STRICT;
CREATE TABLE task (
  key     TEXT PRIMARY KEY,
  stage   TEXT NOT NULL,
  version TEXT NOT NULL,
  params  TEXT NOT NULL CHECK (json_valid(params)),
  created REAL NOT NULL
) STRICT;
CREATE INDEX task_by_stage ON task(stage);
CREATE TABLE campaign_task (
  campaign TEXT NOT NULL REFERENCES campaign(name) ON DELETE CASCADE,
  key      TEXT NOT NULL REFERENCES task(key) ON DELETE CASCADE,
  name     TEXT NOT NULL,
  labels   TEXT NOT NULL CHECK (json_valid(labels)),
  PRIMARY KEY (campaign, key)
) STRICT;
CREATE INDEX campaign_task_by_key ON campaign_task(key);
CREATE TABLE task_input (
  key          TEXT NOT NULL REFERENCES task(key) ON DELETE CASCADE,
  ordinal      INTEGER NOT NULL,
  upstream_key TEXT NOT NULL REFERENCES task(key),
  name         TEXT NOT NULL,
  PRIMARY KEY (key, ordinal)
) STRICT;
CREATE INDEX task_input_by_upstream ON task_input(upstream_key);
CREATE TABLE attempt (
  id              INTEGER PRIMARY KEY,
  key             TEXT NOT NULL REFERENCES task(key) ON DELETE CASCADE,
  executor        TEXT NOT NULL,
  host            TEXT NOT NULL,
  job_id          TEXT NOT NULL,
  start           REAL NOT NULL,
  "end"           REAL,
  status          TEXT NOT NULL CHECK (status IN ('running', 'ok', 'failed', 'timeout', 'cancelled', 'lost')),
  error           TEXT NOT NULL DEFAULT '',
  wall_s          REAL,
  cpu_s           REAL,
  peak_rss_mb     REAL,
  dpiflow_version TEXT NOT NULL,
  stage_version   TEXT NOT NULL,
  warnings        TEXT NOT NULL DEFAULT '[]' CHECK (json_valid(warnings))
) STRICT;
CREATE INDEX attempt_by_key ON attempt(key);
CREATE INDEX attempt_running ON attempt(status) WHERE status = 'running';
CREATE TABLE result (
  key     TEXT PRIMARY KEY REFERENCES task(key) ON DELETE CASCADE,
  result  TEXT NOT NULL CHECK (json_valid(result)),
  attempt INTEGER REFERENCES attempt(id) ON DELETE SET NULL,
  created REAL NOT NULL
) STRICT;
CREATE TABLE artefact (
  key  TEXT PRIMARY KEY REFERENCES task(key) ON DELETE CASCADE,
  path TEXT NOT NULL
) STRICT;
CREATE TABLE typed_table (
  name    TEXT PRIMARY KEY,
  stage   TEXT NOT NULL,
  columns TEXT NOT NULL CHECK (json_valid(columns)),
  doc     TEXT NOT NULL
) STRICT;
CREATE TABLE typed_view (
  name       TEXT PRIMARY KEY,
  stage      TEXT NOT NULL,
  table_name TEXT NOT NULL,
  doc        TEXT NOT NULL
) STRICT;
)sql",
      // 2: the inputs a result was computed from when they are not all of those its key names (a fan-in
      // that ran with failed inputs, or anything downstream of such a result). NULL = complete.
      R"sql(
ALTER TABLE attempt ADD COLUMN inputs TEXT CHECK (inputs IS NULL OR json_valid(inputs));
ALTER TABLE result ADD COLUMN inputs TEXT CHECK (inputs IS NULL OR json_valid(inputs));
)sql",
  };
  return steps;
}

const std::set<std::string>& reserved_tables() {
  static const std::set<std::string> names = {"campaign",   "task",        "campaign_task",
                                              "task_input", "attempt",     "result",
                                              "artefact",   "typed_table", "typed_view"};
  return names;
}

ColumnType column_type_from_sql(const std::string& t) {
  if (t == "INTEGER") return ColumnType::Integer;
  if (t == "TEXT") return ColumnType::Text;
  return ColumnType::Real;
}

std::string format_scale(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

bool valid_param_path(const std::string& path) {
  std::size_t start = 0;
  for (;;) {
    auto dot = path.find('.', start);
    auto seg = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!sql::is_identifier(seg)) return false;
    if (dot == std::string::npos) return true;
    start = dot + 1;
  }
}

void check_names(const StageSpec& spec, std::map<std::string, std::string>& table_owner) {
  auto fail = [&](const std::string& msg) { throw StoreError("stage '" + spec.name + "': " + msg); };
  for (const auto& t : spec.tables) {
    if (!sql::is_identifier(t.name)) fail("table name '" + t.name + "' is not a plain SQL identifier");
    if (reserved_tables().count(t.name)) fail("table name '" + t.name + "' is one of the store's own tables");
    auto [it, fresh] = table_owner.emplace(t.name, spec.name);
    if (!fresh) fail("table '" + t.name + "' is already declared by stage '" + it->second + "'");
    std::set<std::string> seen;
    for (const auto& c : t.columns) {
      if (!sql::is_identifier(c.name))
        fail("column '" + t.name + "." + c.name + "' is not a plain SQL identifier");
      if (c.name == "key" || c.name == "row")
        fail("column '" + t.name + "." + c.name + "' uses a reserved name");
      if (!seen.insert(c.name).second) fail("column '" + t.name + "." + c.name + "' is declared twice");
    }
  }
}

}  // namespace

int schema_version() {
  return int(migrations().size());
}

double now_unix() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

const char* sql_type(ColumnType t) {
  switch (t) {
    case ColumnType::Real:
      return "REAL";
    case ColumnType::Integer:
      return "INTEGER";
    case ColumnType::Text:
      return "TEXT";
  }
  return "REAL";
}

void migrate(sql::Db& db) {
  const auto& steps = migrations();
  auto current = db.scalar("PRAGMA user_version");
  if (current > std::int64_t(steps.size()))
    throw StoreError("store " + db.path() + " has schema version " + std::to_string(current) +
                     ", newer than this dpiflow (" + std::to_string(steps.size()) + "): use a newer dpiflow");
  if (current == 0 && db.scalar("SELECT count(*) FROM sqlite_schema") > 0)
    throw StoreError("file " + db.path() + " is an SQLite database but not a dpiflow store (user_version 0)");
  for (auto v = current; v < std::int64_t(steps.size()); ++v) {
    sql::Transaction txn(db);
    try {
      db.exec(steps[std::size_t(v)]);
      db.exec("PRAGMA user_version = " + std::to_string(v + 1));
    } catch (const StoreError& e) {
      throw StoreError("migration of " + db.path() + " to schema version " + std::to_string(v + 1) +
                       " failed (nothing changed): " + e.what());
    }
    txn.commit();
  }
}

std::map<std::string, TableMeta> load_table_catalogue(sql::Db& db) {
  std::map<std::string, TableMeta> out;
  auto q = db.use("SELECT name, stage, columns FROM typed_table ORDER BY name");
  while (q->step()) {
    TableMeta m;
    m.name = q->text(0);
    m.stage = q->text(1);
    for (const auto& c : Json::parse(q->text(2))) {
      ColumnSpec col;
      col.name = c.at("name").get<std::string>();
      col.type = column_type_from_sql(c.at("type").get<std::string>());
      m.columns.push_back(col);
    }
    out.emplace(m.name, std::move(m));
  }
  return out;
}

void refresh_stage_schema(sql::Db& db, const StageRegistry& registry) {
  std::map<std::string, std::string> table_owner;
  for (const auto& name : registry.names()) check_names(*registry.find(name), table_owner);

  auto catalogue = load_table_catalogue(db);
  sql::Transaction txn(db);

  // Every view goes: they are derived, cheap, and must follow the current declarations.
  std::vector<std::string> views;
  {
    auto q = db.use("SELECT name FROM sqlite_schema WHERE type = 'view'");
    while (q->step()) views.push_back(q->text(0));
  }
  for (const auto& v : views) db.exec("DROP VIEW " + sql::quote_ident(v));
  db.exec("DELETE FROM typed_view");
  std::set<std::string> view_names;

  for (const auto& stage_name : registry.names()) {
    const StageSpec& spec = *registry.find(stage_name);
    for (const auto& t : spec.tables) {
      const auto qt = sql::quote_ident(t.name);
      // Existing columns of the table in the file (name -> SQL type).
      std::map<std::string, std::string> existing;
      std::vector<std::string> existing_order;
      {
        auto q = db.use("SELECT name, type FROM pragma_table_info(?)");
        q->bind(1, t.name);
        while (q->step()) {
          existing.emplace(q->text(0), q->text(1));
          existing_order.push_back(q->text(0));
        }
      }
      if (existing.empty()) {
        std::string ddl =
            "CREATE TABLE " + qt +
            " (\"key\" TEXT NOT NULL REFERENCES task(key) ON DELETE CASCADE, \"row\" INTEGER NOT NULL";
        for (const auto& c : t.columns) ddl += ", " + sql::quote_ident(c.name) + " " + sql_type(c.type);
        ddl += ") STRICT";
        db.exec(ddl);
      } else {
        auto owner = catalogue.find(t.name);
        if (owner != catalogue.end() && owner->second.stage != spec.name)
          throw StoreError("stage '" + spec.name + "' declares table '" + t.name +
                           "', which the store holds for stage '" + owner->second.stage + "'");
        for (const auto& c : t.columns) {
          auto it = existing.find(c.name);
          if (it == existing.end()) {
            db.exec("ALTER TABLE " + qt + " ADD COLUMN " + sql::quote_ident(c.name) + " " + sql_type(c.type));
            existing_order.push_back(c.name);
          } else if (it->second != sql_type(c.type)) {
            throw StoreError("stage '" + spec.name + "' declares column " + t.name + "." + c.name + " as " +
                             sql_type(c.type) + " but the store holds it as " + it->second +
                             ": a column never changes type; give the new one another name");
          }
        }
      }
      db.exec("CREATE INDEX IF NOT EXISTS " + sql::quote_ident(t.name + "_by_key") + " ON " + qt +
              " (\"key\", \"row\")");

      // Catalogue: declared columns first (declared order), then older columns the declaration dropped.
      Json cols = Json::array();
      std::set<std::string> listed;
      for (const auto& c : t.columns) {
        cols.push_back({{"name", c.name}, {"type", sql_type(c.type)}});
        listed.insert(c.name);
      }
      for (const auto& n : existing_order)
        if (n != "key" && n != "row" && !listed.count(n))
          cols.push_back({{"name", n}, {"type", existing.count(n) ? existing[n] : "REAL"}});
      auto up = db.use(
          "INSERT INTO typed_table(name, stage, columns, doc) VALUES (?, ?, ?, ?) "
          "ON CONFLICT(name) DO UPDATE SET stage = excluded.stage, columns = excluded.columns, doc = "
          "excluded.doc");
      up->bind(1, t.name).bind(2, spec.name).bind(3, cols.dump()).bind(4, t.doc);
      up->run();
    }

    for (const auto& v : spec.views) {
      auto fail = [&](const std::string& msg) {
        throw StoreError("stage '" + spec.name + "', view '" + v.name + "': " + msg);
      };
      if (!sql::is_identifier(v.name)) fail("the name is not a plain SQL identifier");
      if (reserved_tables().count(v.name) || table_owner.count(v.name)) fail("the name is already a table's");
      if (!view_names.insert(v.name).second) fail("another view of the same name is declared");
      const TableSpec* table = nullptr;
      for (const auto& t : spec.tables)
        if (t.name == v.table) table = &t;
      if (!table) fail("table '" + v.table + "' is not declared by the stage");
      std::set<std::string> names = {"key"};
      std::string sel = "SELECT t.\"key\" AS \"key\"";
      for (const auto& p : v.params) {
        if (!sql::is_identifier(p.name)) fail("column '" + p.name + "' is not a plain SQL identifier");
        if (!valid_param_path(p.param_path))
          fail("parameter path '" + p.param_path + "' is not a dotted name");
        if (!names.insert(p.name).second) fail("column '" + p.name + "' appears twice");
        std::string expr = "json_extract(task.params, '$." + p.param_path + "')";
        if (p.scale != 1.0) expr += " * " + format_scale(p.scale);
        sel += ", " + expr + " AS " + sql::quote_ident(p.name);
      }
      for (const auto& c : table->columns) {
        if (!names.insert(c.name).second) fail("column '" + c.name + "' appears twice (parameter and table)");
        sel += ", t." + sql::quote_ident(c.name);
      }
      std::string from = " FROM " + sql::quote_ident(table->name) + " t JOIN task ON task.key = t.\"key\"";
      if (v.cost_columns) {
        for (const char* c : {"wall_s", "cpu_s", "peak_rss_mb"})
          if (!names.insert(c).second) fail(std::string("column '") + c + "' clashes with a cost column");
        sel += ", attempt.wall_s AS wall_s, attempt.cpu_s AS cpu_s, attempt.peak_rss_mb AS peak_rss_mb";
        from +=
            " LEFT JOIN result ON result.key = t.\"key\" LEFT JOIN attempt ON attempt.id = result.attempt";
      }
      db.exec("CREATE VIEW " + sql::quote_ident(v.name) + " AS " + sel + from);
      auto ins = db.use("INSERT INTO typed_view(name, stage, table_name, doc) VALUES (?, ?, ?, ?)");
      ins->bind(1, v.name).bind(2, spec.name).bind(3, v.table).bind(4, v.doc);
      ins->run();
    }
  }
  txn.commit();
  db.clear_cache();
}

}  // namespace dpiflow::store
