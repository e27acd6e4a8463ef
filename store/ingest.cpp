// Store::ingest: validate a batch of finished tasks against their stages' declarations, then write results,
// typed rows and attempts in one transaction and move the artefact directories into the store, all or
// nothing.
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

#include "engine/core/row_file.hpp"
#include "store/store_impl.hpp"

namespace fs = std::filesystem;

namespace dpiflow::store {
namespace {

struct TableWrite {
  std::string table;
  std::string insert_sql;         // INSERT INTO "t"("key","row",<given columns>) VALUES (...)
  std::vector<ColumnType> types;  // per given column
  const Rows* rows = nullptr;
};

struct Checked {
  std::string stage;
  std::vector<const TableSpec*> stage_tables;
  std::vector<TableWrite> writes;
  std::string result_json;
  std::string warnings_json;
};

std::string short_key(const std::string& k) {
  return k.substr(0, 12);
}

// "" if `v` fits column type `t`; else what is wrong.
std::string check_cell(const Json& v, ColumnType t) {
  if (v.is_null()) return "";
  switch (t) {
    case ColumnType::Real:
      if (!v.is_number()) return "expected a number, got " + v.dump();
      if (!std::isfinite(v.get<double>())) return "non-finite number (NaN or Inf) is not allowed";
      return "";
    case ColumnType::Integer:
      if (v.is_boolean() || v.is_number_integer()) return "";
      if (v.is_number_float()) {
        double d = v.get<double>();
        if (!std::isfinite(d)) return "non-finite number (NaN or Inf) is not allowed";
        if (d == std::floor(d) && std::fabs(d) < 9.0e15) return "";
        return "expected an integer, got " + v.dump();
      }
      return "expected an integer, got " + v.dump();
    case ColumnType::Text:
      if (!v.is_string()) return "expected a string, got " + v.dump();
      return "";
  }
  return "";
}

void bind_cell(sql::Stmt& s, int i, const Json& v, ColumnType t) {
  if (v.is_null()) {
    s.bind_null(i);
  } else if (t == ColumnType::Text) {
    s.bind(i, v.get_ref<const std::string&>());
  } else if (t == ColumnType::Integer) {
    if (v.is_boolean())
      s.bind(i, std::int64_t(v.get<bool>() ? 1 : 0));
    else if (v.is_number_unsigned())
      s.bind(i, std::int64_t(v.get<std::uint64_t>()));
    else if (v.is_number_integer())
      s.bind(i, v.get<std::int64_t>());
    else
      s.bind(i, std::int64_t(v.get<double>()));
  } else {
    s.bind(i, v.get<double>());
  }
}

// A streamed cell (from a row file): "" if it fits column type `t`; else what is wrong. The same rules as
// check_cell.
std::string check_cell(const Cell& v, ColumnType t) {
  switch (v.kind) {
    case Cell::Kind::Null:
      return "";
    case Cell::Kind::Integer:
      if (t == ColumnType::Text) return "expected a string, got " + std::to_string(v.i);
      return "";
    case Cell::Kind::Real:
      if (!std::isfinite(v.d)) return "non-finite number (NaN or Inf) is not allowed";
      if (t == ColumnType::Text) return "expected a string, got " + Json(v.d).dump();
      if (t == ColumnType::Integer && !(v.d == std::floor(v.d) && std::fabs(v.d) < 9.0e15))
        return "expected an integer, got " + Json(v.d).dump();
      return "";
    case Cell::Kind::Text:
      if (t != ColumnType::Text) return "expected a number, got " + Json(std::string(v.s)).dump();
      return "";
  }
  return "";
}

void bind_cell(sql::Stmt& s, int i, const Cell& v, ColumnType t) {
  switch (v.kind) {
    case Cell::Kind::Null:
      s.bind_null(i);
      break;
    case Cell::Kind::Integer:
      if (t == ColumnType::Real)
        s.bind(i, double(v.i));
      else
        s.bind(i, v.i);
      break;
    case Cell::Kind::Real:
      if (t == ColumnType::Integer)
        s.bind(i, std::int64_t(v.d));
      else
        s.bind(i, v.d);
      break;
    case Cell::Kind::Text:
      s.bind(i, v.s);
      break;
  }
}

// The rows of a streamed table from its row file, in chunks (never all in memory), each row validated as
// check_task validates returned rows; a file cut short or damaged throws before the transaction commits.
void insert_streamed(sql::Db& db, const std::string& key, const TableWrite& w) {
  const Rows& rows = *w.rows;
  try {
    RowFileReader in(rows.file);
    if (in.columns() != rows.columns)
      throw StoreError("table " + w.table + ": row file " + rows.file + " holds other columns");
    if (in.declared_rows() != rows.count)
      throw StoreError("table " + w.table + ": row file " + rows.file + " holds " +
                       std::to_string(in.declared_rows()) + " rows, the result says " +
                       std::to_string(rows.count));
    auto ins = db.use(w.insert_sql);
    std::vector<Cell> row;
    std::int64_t r = 0;
    // Every parameter is bound again for each row, so the statement is only reset (sqlite3_reset keeps the
    // bindings): the key is bound once.
    ins->bind(1, key);
    while (in.next(row)) {
      ins->bind(2, r);
      for (std::size_t k = 0; k < row.size(); ++k) {
        if (row[k].kind != Cell::Kind::Integer || w.types[k] == ColumnType::Text) {  // the common case: ok
          auto problem = check_cell(row[k], w.types[k]);
          if (!problem.empty())
            throw StoreError("table " + w.table + ", row " + std::to_string(r) + ", column '" +
                             rows.columns[k] + "': " + problem);
        }
        bind_cell(*ins, int(k) + 3, row[k], w.types[k]);
      }
      ins->run();
      sqlite3_reset(ins->raw());
      ++r;
    }
  } catch (const RowFileError& e) {
    throw StoreError(std::string("table ") + w.table + ": " + e.what());
  }
}

std::string check_task(sql::Db& db, const StageRegistry* registry, const FinishedTask& t, Checked* out) {
  const std::string who = "task " + short_key(t.key);
  std::string stage;
  {
    auto q = db.use("SELECT stage FROM task WHERE key = ?");
    q->bind(1, t.key);
    if (!q->step()) return who + ": not registered in the store (register_campaign first)";
    stage = q->text(0);
  }
  const std::string where = who + " (stage " + stage + ")";
  if (!registry) return where + ": the store was opened without a stage registry";
  const StageSpec* spec = registry->find(stage);
  if (!spec) return where + ": stage '" + stage + "' is not known to this build";
  if (!t.output.result.is_object()) return where + ": the result is not a JSON object";
  if (!all_finite(t.output.result)) return where + ": the result holds a non-finite number (NaN or Inf)";

  Checked c;
  c.stage = stage;
  for (const auto& ts : spec->tables) c.stage_tables.push_back(&ts);
  for (const auto& [tname, rows] : t.output.tables) {
    const TableSpec* ts = nullptr;
    std::vector<std::string> names;
    for (const auto& s : spec->tables) {
      names.push_back(s.name);
      if (s.name == tname) ts = &s;
    }
    if (!ts) {
      auto hint = nearest(tname, names);
      return where + ": table '" + tname + "' is not declared by the stage" +
             (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)");
    }
    TableWrite w;
    w.table = tname;
    w.rows = &rows;
    std::string cols = "\"key\", \"row\"", params = "?, ?";
    std::set<std::string> seen;
    std::vector<std::string> declared;
    for (const auto& col : ts->columns) declared.push_back(col.name);
    for (const auto& cname : rows.columns) {
      const ColumnSpec* cs = nullptr;
      for (const auto& col : ts->columns)
        if (col.name == cname) cs = &col;
      if (!cs) {
        auto hint = nearest(cname, declared);
        return where + ": table " + tname + ": column '" + cname + "' is not declared" +
               (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)");
      }
      if (!seen.insert(cname).second)
        return where + ": table " + tname + ": column '" + cname + "' given twice";
      cols += ", " + sql::quote_ident(cname);
      params += ", ?";
      w.types.push_back(cs->type);
    }
    if (!rows.file.empty()) {  // streamed: its cells are checked as they are inserted (insert_streamed)
      if (!rows.data.empty()) return where + ": table " + tname + ": both a row file and rows";
      w.insert_sql = "INSERT INTO " + sql::quote_ident(tname) + " (" + cols + ") VALUES (" + params + ")";
      c.writes.push_back(std::move(w));
      continue;
    }
    if (!rows.data.is_array()) return where + ": table " + tname + ": rows are not an array";
    std::size_t r = 0;
    for (const auto& row : rows.data) {
      if (!row.is_array() || row.size() != rows.columns.size())
        return where + ": table " + tname + ", row " + std::to_string(r) + ": expected an array of " +
               std::to_string(rows.columns.size()) + " cells";
      for (std::size_t i = 0; i < row.size(); ++i) {
        auto problem = check_cell(row[i], w.types[i]);
        if (!problem.empty())
          return where + ": table " + tname + ", row " + std::to_string(r) + ", column '" + rows.columns[i] +
                 "': " + problem;
      }
      ++r;
    }
    w.insert_sql = "INSERT INTO " + sql::quote_ident(tname) + " (" + cols + ") VALUES (" + params + ")";
    c.writes.push_back(std::move(w));
  }
  std::vector<std::string> warnings = t.info.warnings;
  for (const auto& w : t.output.warnings)
    if (std::find(warnings.begin(), warnings.end(), w) == warnings.end()) warnings.push_back(w);
  c.warnings_json = Json(warnings).dump();
  c.result_json = t.output.result.dump();
  if (out) *out = std::move(c);
  return "";
}

// Artefact directory moves of one batch, undone in reverse order unless committed.
class ArtefactMoves {
 public:
  explicit ArtefactMoves(std::string root) : root_(std::move(root)) {}
  ~ArtefactMoves() {
    if (!committed_) undo();
  }

  // Move `src` to <root>/<key>; returns the stored relative path.
  std::string move(const std::string& key, const std::string& src) {
    const fs::path dst = fs::path(root_) / key;
    std::error_code ec;
    if (!fs::exists(src, ec)) {
      // A re-ingest after a crash between the move and the commit: the directory is already in place.
      if (fs::is_directory(dst, ec)) return key;
      throw StoreError("task " + short_key(key) + ": artefact directory " + src + " does not exist");
    }
    Move m{src, dst.string(), "", false};
    if (fs::exists(dst, ec)) {  // a rerun replaces the stored artefacts; keep the old ones until commit
      m.backup = dst.string() + ".replaced";
      fs::remove_all(m.backup, ec);
      fs::rename(dst, m.backup, ec);
      if (ec) throw StoreError("cannot set aside old artefacts " + dst.string() + ": " + ec.message());
    }
    fs::rename(src, dst, ec);
    if (ec == std::errc::cross_device_link) {
      // Another file system: copy into a temporary name, then rename into place (atomic on the store's side).
      const fs::path tmp = fs::path(root_) / (".tmp-" + key);
      fs::remove_all(tmp, ec);
      fs::copy(src, tmp, fs::copy_options::recursive, ec);
      if (!ec) fs::rename(tmp, dst, ec);
      if (ec) {
        fs::remove_all(tmp);
        restore_backup(m);
        throw StoreError("cannot copy artefacts " + src + " into the store: " + ec.message());
      }
      m.copied = true;
    } else if (ec) {
      restore_backup(m);
      throw StoreError("cannot move artefacts " + src + " to " + dst.string() + ": " + ec.message());
    }
    moves_.push_back(std::move(m));
    return key;
  }

  void commit() {
    committed_ = true;
    std::error_code ec;
    for (const auto& m : moves_) {
      if (!m.backup.empty()) fs::remove_all(m.backup, ec);
      if (m.copied) fs::remove_all(m.src, ec);
    }
  }

 private:
  struct Move {
    std::string src, dst, backup;
    bool copied;
  };
  static void restore_backup(const Move& m) {
    std::error_code ec;
    if (!m.backup.empty()) fs::rename(m.backup, m.dst, ec);
  }
  void undo() {
    std::error_code ec;
    for (auto it = moves_.rbegin(); it != moves_.rend(); ++it) {
      if (it->copied)
        fs::remove_all(it->dst, ec);
      else
        fs::rename(it->dst, it->src, ec);
      restore_backup(*it);
    }
  }
  std::string root_;
  std::vector<Move> moves_;
  bool committed_ = false;
};

}  // namespace

std::string Store::validate(const FinishedTask& task) {
  return check_task(*impl_->db, impl_->registry, task, nullptr);
}

void Store::ingest(std::vector<FinishedTask>& batch) {
  impl_->require_coordinator("ingest");
  if (batch.empty()) return;
  auto& db = *impl_->db;
  // The write transaction opens first: the validation reads below then run inside it (one read snapshot, no
  // per-statement locking of the WAL index) and nothing is written before every task passed.
  sql::Transaction txn(db);
  // 1. Validate everything before writing anything.
  std::vector<Checked> checked(batch.size());
  std::set<std::string> keys;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    if (!keys.insert(batch[i].key).second)
      throw StoreError("ingest: task " + short_key(batch[i].key) + " appears twice in one batch");
    auto problem = check_task(db, impl_->registry, batch[i], &checked[i]);
    if (!problem.empty()) throw StoreError("ingest refused (nothing written): " + problem);
  }
  // 2. The same transaction; artefacts moved inside it and moved back if anything fails.
  ArtefactMoves moves(artefact_root());
  const double now = now_unix();
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const FinishedTask& t = batch[i];
    const Checked& c = checked[i];
    try {
      bool had_result = false;
      {
        auto q = db.use("SELECT 1 FROM result WHERE key = ?");
        q->bind(1, t.key);
        had_result = q->step();
      }
      if (had_result)  // a rerun: the new rows replace the old ones
        for (const TableSpec* ts : c.stage_tables) {
          auto del = db.use("DELETE FROM " + sql::quote_ident(ts->name) + " WHERE \"key\" = ?");
          del->bind(1, t.key);
          del->run();
        }
      for (const auto& w : c.writes) {
        if (!w.rows->file.empty()) {
          insert_streamed(db, t.key, w);
          continue;
        }
        auto ins = db.use(w.insert_sql);
        std::int64_t r = 0;
        for (const auto& row : w.rows->data) {
          ins->bind(1, t.key).bind(2, r++);
          for (std::size_t k = 0; k < row.size(); ++k) bind_cell(*ins, int(k) + 3, row[k], w.types[k]);
          ins->run();
          ins->reset();
        }
      }
      std::int64_t attempt = t.attempt;
      const double end = t.info.end_unix > 0 ? t.info.end_unix : now;
      auto bind_num = [](sql::Stmt& s, int k, double v) {
        if (std::isfinite(v))
          s.bind(k, v);
        else
          s.bind_null(k);
      };
      if (attempt > 0) {
        auto q = db.use(
            "UPDATE attempt SET status = 'ok', \"end\" = ?, error = '', wall_s = ?, cpu_s = ?, peak_rss_mb = "
            "?, "
            "warnings = ?, job_id = CASE WHEN ? = '' THEN job_id ELSE ? END WHERE id = ? AND key = ?");
        q->bind(1, end);
        bind_num(*q, 2, t.info.wall_s);
        bind_num(*q, 3, t.info.cpu_s);
        bind_num(*q, 4, t.info.peak_rss_mb);
        q->bind(5, c.warnings_json)
            .bind(6, t.info.job_id)
            .bind(7, t.info.job_id)
            .bind(8, attempt)
            .bind(9, t.key);
        q->run();
        if (db.changes() != 1)
          throw StoreError("attempt " + std::to_string(attempt) + " does not belong to this task");
      } else {  // no begin_attempt (e.g. a reconciled spool file): record the attempt now
        auto q = db.use(
            "INSERT INTO attempt(key, executor, host, job_id, start, \"end\", status, wall_s, cpu_s, "
            "peak_rss_mb, dpiflow_version, stage_version, warnings, inputs) "
            "VALUES (?, ?, ?, ?, ?, ?, 'ok', ?, ?, ?, ?, ?, ?, ?)");
        q->bind(1, t.key).bind(2, t.info.executor).bind(3, t.info.host).bind(4, t.info.job_id);
        q->bind(5, t.info.start_unix > 0 ? t.info.start_unix : end).bind(6, end);
        bind_num(*q, 7, t.info.wall_s);
        bind_num(*q, 8, t.info.cpu_s);
        bind_num(*q, 9, t.info.peak_rss_mb);
        q->bind(10, t.info.dpiflow_version).bind(11, t.info.stage_version).bind(12, c.warnings_json);
        if (t.info.inputs.empty())
          q->bind_null(13);
        else
          q->bind(13, t.info.inputs);
        q->run();
        attempt = db.last_insert_rowid();
      }
      {
        auto q = db.use(
            "INSERT INTO result(key, result, attempt, created, inputs) VALUES (?1, ?2, ?3, ?4, "
            "(SELECT inputs FROM attempt WHERE id = ?3)) ON CONFLICT(key) DO UPDATE SET result = "
            "excluded.result, attempt = excluded.attempt, created = excluded.created, inputs = "
            "excluded.inputs");
        q->bind(1, t.key).bind(2, c.result_json).bind(3, attempt).bind(4, now);
        q->run();
      }
      if (!t.artefact_src.empty()) {
        auto rel = moves.move(t.key, t.artefact_src);
        auto q = db.use(
            "INSERT INTO artefact(key, path) VALUES (?, ?) ON CONFLICT(key) DO UPDATE SET path = "
            "excluded.path");
        q->bind(1, t.key).bind(2, rel);
        q->run();
      }
    } catch (const StoreError& e) {
      throw StoreError("ingest refused (batch rolled back): task " + short_key(t.key) + " (stage " + c.stage +
                       "): " + e.what());
    }
  }
  txn.commit();  // throws (and `moves` undoes the moves) if the commit fails
  moves.commit();
}

}  // namespace dpiflow::store
