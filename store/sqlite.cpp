#include "store/sqlite.hpp"

namespace dpiflow::store::sql {
namespace {

// Result codes that say the file or the file system cannot be used (not a bug of dpiflow's).
bool environment_error(int rc) {
  switch (rc & 0xff) {
    case SQLITE_CANTOPEN:
    case SQLITE_NOTADB:
    case SQLITE_CORRUPT:
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_READONLY:
    case SQLITE_PERM:
    case SQLITE_NOLFS:
      return true;
    default:
      return false;
  }
}

[[noreturn]] void fail(int rc, const std::string& msg) {
  if (environment_error(rc)) throw StoreUnusable(msg);
  throw StoreError(msg);
}

}  // namespace

bool is_identifier(std::string_view s) {
  if (s.empty() || s.size() > 128) return false;
  auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  if (!alpha(s[0])) return false;
  for (char c : s)
    if (!alpha(c) && !(c >= '0' && c <= '9')) return false;
  return true;
}

std::string quote_ident(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

// ---- Stmt ------------------------------------------------------------------------------------------------
Stmt::Stmt(sqlite3* db, std::string_view sql) : db_(db) {
  const char* tail = nullptr;
  int rc = sqlite3_prepare_v3(db, sql.data(), int(sql.size()), SQLITE_PREPARE_PERSISTENT, &stmt_, &tail);
  if (rc != SQLITE_OK)
    fail(rc, "cannot prepare SQL (" + std::string(sqlite3_errmsg(db)) + "): " + std::string(sql));
  if (!stmt_) throw StoreError("empty SQL statement");
}

Stmt::~Stmt() {
  sqlite3_finalize(stmt_);
}

void Stmt::check_bind(int rc, int i) {
  if (rc != SQLITE_OK)
    throw StoreError("cannot bind parameter " + std::to_string(i) + ": " + std::string(sqlite3_errmsg(db_)));
}
Stmt& Stmt::bind(int i, double v) {
  check_bind(sqlite3_bind_double(stmt_, i, v), i);
  return *this;
}
Stmt& Stmt::bind(int i, std::int64_t v) {
  check_bind(sqlite3_bind_int64(stmt_, i, v), i);
  return *this;
}
Stmt& Stmt::bind(int i, std::string_view v) {
  check_bind(sqlite3_bind_text64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT, SQLITE_UTF8), i);
  return *this;
}
Stmt& Stmt::bind_null(int i) {
  check_bind(sqlite3_bind_null(stmt_, i), i);
  return *this;
}

bool Stmt::step() {
  int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  std::string msg = sqlite3_errmsg(db_);
  const char* sqltext = sqlite3_sql(stmt_);
  sqlite3_reset(stmt_);
  if (rc == SQLITE_BUSY) throw StoreError("store is busy (another connection holds a write lock): " + msg);
  fail(rc, msg + " [in: " + std::string(sqltext ? sqltext : "?") + "]");
}

void Stmt::run() {
  while (step()) {
  }
}

void Stmt::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::string Stmt::text(int c) const {
  const auto* p = sqlite3_column_text(stmt_, c);
  if (!p) return {};
  return std::string(reinterpret_cast<const char*>(p), std::size_t(sqlite3_column_bytes(stmt_, c)));
}

// ---- Db ---------------------------------------------------------------------------------------------------
Db::Db(const std::string& path, int flags) : path_(path) {
  int rc = sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close_v2(db_);
    db_ = nullptr;
    if (rc == SQLITE_CANTOPEN) throw StoreUnusable("cannot open store " + path + ": " + msg);
    fail(rc, "store " + path + ": " + msg);
  }
  sqlite3_extended_result_codes(db_, 1);
}

Db::~Db() {
  cache_.clear();  // finalize statements before closing
  sqlite3_close_v2(db_);
}

void Db::exec(const std::string& sql) {
  char* err = nullptr;
  int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    fail(rc, "store " + path_ + ": " + msg + " [in: " + sql.substr(0, 200) + "]");
  }
}

std::unique_ptr<Stmt> Db::prepare(std::string_view sql) {
  return std::make_unique<Stmt>(db_, sql);
}

StmtUse Db::use(const std::string& sql) {
  auto it = cache_.find(sql);
  if (it == cache_.end()) it = cache_.emplace(sql, std::make_unique<Stmt>(db_, sql)).first;
  return StmtUse(*it->second);
}

std::int64_t Db::scalar(const std::string& sql) {
  auto s = prepare(sql);
  if (!s->step()) return 0;
  return s->integer(0);
}

// ---- Transaction -----------------------------------------------------------------------------------------
Transaction::Transaction(Db& db) : db_(db) {
  db_.exec("BEGIN IMMEDIATE");
  open_ = true;
}

Transaction::~Transaction() {
  if (open_) sqlite3_exec(db_.raw(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  db_.exec("COMMIT");
  open_ = false;
}

}  // namespace dpiflow::store::sql
