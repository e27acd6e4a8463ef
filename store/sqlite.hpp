// A small RAII wrapper over the sqlite3 C API: a connection, prepared statements (cached per SQL text), and
// transactions. Every value reaches SQLite through a bound parameter; SQL text is built only from validated
// identifiers (see is_identifier()).
#pragma once
#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

#include "store/store.hpp"

namespace dpiflow::store::sql {

// [A-Za-z_][A-Za-z0-9_]*: the only names ever spliced into SQL text (always double-quoted as well).
bool is_identifier(std::string_view s);
// "name" with embedded quotes doubled (callers pass validated identifiers; this is belt and braces).
std::string quote_ident(std::string_view s);

class Stmt {
 public:
  Stmt(sqlite3* db, std::string_view sql);
  ~Stmt();
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  Stmt& bind(int i, double v);
  Stmt& bind(int i, std::int64_t v);
  Stmt& bind(int i, int v) { return bind(i, std::int64_t(v)); }
  Stmt& bind(int i, std::string_view v);
  Stmt& bind(int i, const char* v) { return bind(i, std::string_view(v)); }
  Stmt& bind(int i, const std::string& v) { return bind(i, std::string_view(v)); }
  Stmt& bind_null(int i);

  // Advance: true if a row is available, false when done; throws StoreError on failure.
  bool step();
  // Run to completion (for statements without rows).
  void run();
  void reset();

  int columns() const { return sqlite3_column_count(stmt_); }
  int type(int c) const { return sqlite3_column_type(stmt_, c); }
  bool is_null(int c) const { return type(c) == SQLITE_NULL; }
  double real(int c) const { return sqlite3_column_double(stmt_, c); }
  std::int64_t integer(int c) const { return sqlite3_column_int64(stmt_, c); }
  std::string text(int c) const;
  const char* name(int c) const { return sqlite3_column_name(stmt_, c); }
  sqlite3_stmt* raw() const { return stmt_; }

 private:
  void check_bind(int rc, int i);
  sqlite3_stmt* stmt_ = nullptr;
  sqlite3* db_ = nullptr;
};

// A cached statement in use: reset (and its bindings cleared) when the handle goes out of scope, so that no
// statement is ever left holding a read snapshot.
class StmtUse {
 public:
  explicit StmtUse(Stmt& s) : s_(&s) {}
  ~StmtUse() {
    if (s_) s_->reset();
  }
  StmtUse(StmtUse&& o) noexcept : s_(o.s_) { o.s_ = nullptr; }
  StmtUse(const StmtUse&) = delete;
  StmtUse& operator=(const StmtUse&) = delete;
  Stmt* operator->() const { return s_; }
  Stmt& operator*() const { return *s_; }

 private:
  Stmt* s_;
};

class Db {
 public:
  // flags: SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, or SQLITE_OPEN_READONLY. Throws StoreError.
  Db(const std::string& path, int flags);
  ~Db();
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  sqlite3* raw() const { return db_; }
  const std::string& path() const { return path_; }

  // Run SQL without parameters or rows (schema, pragmas, BEGIN/COMMIT). May hold several statements.
  void exec(const std::string& sql);
  // A new, uncached statement (for SQL built at run time, e.g. a query over a view).
  std::unique_ptr<Stmt> prepare(std::string_view sql);
  // A statement prepared once per connection and reused; reset when the handle dies.
  StmtUse use(const std::string& sql);
  // Forget cached statements (after a schema change that drops tables they read).
  void clear_cache() { cache_.clear(); }
  // A single integer from a query without parameters (PRAGMA user_version, count(*)).
  std::int64_t scalar(const std::string& sql);

  std::int64_t last_insert_rowid() const { return sqlite3_last_insert_rowid(db_); }
  int changes() const { return sqlite3_changes(db_); }
  std::string errmsg() const { return sqlite3_errmsg(db_); }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
  std::unordered_map<std::string, std::unique_ptr<Stmt>> cache_;
};

// An existing store for reading (store.cpp): Store::check_file, then a connection with PRAGMA query_only
// (SQLite read-write, so that closing it last removes -wal and -shm) whose schema version must be this
// build's. StoreError "no store at PATH" if missing, StoreUnusable for everything else it refuses.
std::unique_ptr<Db> open_reader(const std::string& path);

// BEGIN IMMEDIATE ... COMMIT; rolls back in the destructor unless committed.
class Transaction {
 public:
  explicit Transaction(Db& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Db& db_;
  bool open_ = false;
};

}  // namespace dpiflow::store::sql
