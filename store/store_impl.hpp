// Private to store/: the state behind Store and the schema helpers shared by its source files.
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "store/lock.hpp"
#include "store/sqlite.hpp"
#include "store/store.hpp"

namespace dpiflow::store {

// A typed table as the store knows it (from the `typed_table` catalogue, so read-only opens need no
// registry).
struct TableMeta {
  std::string name;
  std::string stage;
  std::vector<ColumnSpec> columns;  // store order: declared columns, then any a newer declaration dropped
};

// Bring the file to schema_version(): each migration step in its own transaction. Throws StoreError.
void migrate(sql::Db& db);
// Coordinator open: typed tables (create / add columns), the catalogue, and every view dropped and recreated.
void refresh_stage_schema(sql::Db& db, const StageRegistry& registry);
// The catalogue of typed tables, by table name.
std::map<std::string, TableMeta> load_table_catalogue(sql::Db& db);

const char* sql_type(ColumnType t);
double now_unix();

struct Store::Impl {
  std::string path;
  Mode mode = Mode::ReadOnly;
  const StageRegistry* registry = nullptr;
  std::unique_ptr<CoordinatorLock> lock;  // before db: released after the connection is closed
  std::unique_ptr<sql::Db> db;
  std::map<std::string, TableMeta> tables;                        // by table name
  std::map<std::string, std::vector<const TableMeta*>> by_stage;  // stage -> its tables

  void load_catalogue();
  void require_coordinator(const char* what) const;
};

}  // namespace dpiflow::store
