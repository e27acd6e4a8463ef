// Reading a store for users: filtered view queries, read-only SQL, a task's provenance, and the formats they
// are written in (table, CSV, JSON). Every connection here cannot write (PRAGMA query_only, an authorizer and
// sqlite3_stmt_readonly; see sql::open_reader), so these work while a coordinator runs and can never change
// the store.
#pragma once
#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/json.hpp"

namespace dpiflow::store {

namespace sql {
class Db;
}

// A bad query from the user (unknown view or column, malformed --where, refused SQL): exit code kBadInput.
class QueryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Rows of a query: each cell is a Json null, integer, float or string.
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<Json>> rows;
};

// Receives a query's rows one at a time (Reader::query and Reader::sql with a sink stream their rows).
class RowSink {
 public:
  virtual ~RowSink() = default;
  virtual void columns(const std::vector<std::string>& names) = 0;  // once, before the rows
  virtual void row(const std::vector<Json>& cells) = 0;             // the cells are valid during the call
};

struct ViewQuery {
  std::string view;
  std::vector<std::string> where;    // "col OP value", OP one of = != < <= > >= ~ (LIKE); ANDed
  std::vector<std::string> columns;  // empty = every column of the view
  std::vector<std::string> order;    // "col" or "col desc" / "col asc"
  std::optional<std::int64_t> limit;
  std::string campaign;  // "" = every campaign
};

// One parsed --where expression. The value is always bound as a parameter, never spliced into SQL.
struct WhereTerm {
  std::string column;
  std::string op;  // = != < <= > >= ~
  Json value;      // number, string, or null (`= null` / `!= null` mean IS NULL / IS NOT NULL)
};
// Throws QueryError with the expression and what is wrong.
WhereTerm parse_where(const std::string& expr);

class Reader {
 public:
  // Throws QueryError if there is no store at `store_path`, StoreUnusable if it cannot be read (not a file,
  // not a dpiflow store, a schema version other than this build's; see sql::open_reader).
  explicit Reader(const std::string& store_path);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  std::vector<std::string> views();
  // Columns of a view; QueryError naming the known views (with a did-you-mean) if unknown.
  std::vector<std::string> columns_of(const std::string& view);
  Table query(const ViewQuery& q);
  // The same, each row handed to `sink` as SQLite returns it (memory does not grow with the rows).
  void query(const ViewQuery& q, RowSink& sink);
  // One read-only SQL statement. QueryError if it is not exactly one statement, or writes, attaches, or
  // changes a pragma (the authorizer's reason is in the message).
  Table sql(const std::string& text);
  void sql(const std::string& text, RowSink& sink);
  // Provenance of one task by key or unique key prefix: stage, version, params, campaigns with labels,
  // upstream and downstream keys, attempts, result, typed row counts and artefact files.
  Json show(const std::string& key_prefix);
  // The schema version and counts of the core tables (for `status`).
  Json summary();
  // At most `seconds` of wall time per statement from now on (0 = no limit, the default). A statement that
  // runs longer is interrupted: QueryError "... stopped at the time limit of S s" followed by `hint`.
  void set_time_limit(double seconds, const std::string& hint = "");

 private:
  std::string path_;
  std::unique_ptr<sql::Db> db_;
  std::string denied_;  // why the authorizer refused the last statement
  double limit_s_ = 0;
  std::string limit_hint_;
  std::chrono::steady_clock::time_point deadline_;
  bool timed_out_ = false;
  static int authorize(void*, int, const char*, const char*, const char*, const char*);
  static int progress(void*);
  [[noreturn]] void fail_step(const char* what);
  Table run(const std::string& text, const std::vector<Json>& params);
  void run(const std::string& text, const std::vector<Json>& params, RowSink& sink);
  std::string view_sql(const ViewQuery& q, std::vector<Json>& params);
};

enum class Format { Table, Csv, Json };
// "table" | "csv" | "json"; QueryError otherwise.
Format parse_format(const std::string& s);
void write_table(const Table& t, Format f, std::ostream& out);
// write_table as the rows come: csv and json are written row by row (constant memory, byte for byte the
// output of write_table); the table format needs every row for its column widths and keeps them until
// finish().
class TableWriter : public RowSink {
 public:
  TableWriter(Format f, std::ostream& out) : f_(f), out_(out) {}
  void columns(const std::vector<std::string>& names) override;
  void row(const std::vector<Json>& cells) override;
  void finish();  // after the last row

 private:
  Format f_;
  std::ostream& out_;
  Table t_;  // Format::Table: the rows; else the columns only
  std::size_t n_ = 0;
};
// Write `content` to `path` atomically: a temporary file in the same directory, fsync, rename.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace dpiflow::store
