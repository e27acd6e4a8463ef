// Store: opening (lock, pragmas, migration, stage schema), campaigns, attempts and reading.
// Ingest lives in ingest.cpp, gc in gc.cpp.
#include "store/store.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <unordered_map>
#include <unordered_set>

#include "store/store_impl.hpp"

namespace fs = std::filesystem;

namespace dpiflow::store {

const char* to_string(AttemptStatus s) {
  switch (s) {
    case AttemptStatus::Running:
      return "running";
    case AttemptStatus::Ok:
      return "ok";
    case AttemptStatus::Failed:
      return "failed";
    case AttemptStatus::Timeout:
      return "timeout";
    case AttemptStatus::Cancelled:
      return "cancelled";
    case AttemptStatus::Lost:
      return "lost";
  }
  return "failed";
}

void Store::Impl::load_catalogue() {
  tables = load_table_catalogue(*db);
  by_stage.clear();
  for (const auto& [name, meta] : tables) by_stage[meta.stage].push_back(&meta);
}

void Store::Impl::require_coordinator(const char* what) const {
  if (mode != Mode::Coordinator)
    throw StoreError(std::string(what) + " needs a coordinator store (opened read-only)");
}

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Store::~Store() = default;

namespace {

std::string errno_text() {
  return std::strerror(errno);
}

// The user_version in bytes 60..63 (big-endian) of an SQLite file's header; StoreUnusable if the file does
// not start with SQLite's magic string. In WAL mode the header can lag behind the WAL (it is rewritten at a
// checkpoint), but versions only grow, so a newer version here is a newer store.
std::int64_t header_version(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw StoreUnusable("cannot read store " + path + ": " + errno_text());
  unsigned char h[100] = {};
  const ssize_t n = ::pread(fd, h, sizeof h, 0);
  ::close(fd);
  if (n != ssize_t(sizeof h) || std::memcmp(h, "SQLite format 3", 16) != 0)
    throw StoreUnusable("file " + path + " is not a dpiflow store (not an SQLite database)");
  return (std::int64_t(h[60]) << 24) | (std::int64_t(h[61]) << 16) | (std::int64_t(h[62]) << 8) |
         std::int64_t(h[63]);
}

std::string newer_than_build(const std::string& path, std::int64_t v) {
  return "store " + path + " has schema version " + std::to_string(v) + ", newer than this dpiflow's (" +
         std::to_string(schema_version()) + "): use a newer dpiflow";
}

// A coordinator creates the store's directory, the file, its lock, -wal, -shm, .artefacts and .spool: the
// nearest existing ancestor of the file must be a directory it may write.
void check_store_place(const std::string& path) {
  std::error_code ec;
  fs::path dir = fs::absolute(fs::path(path), ec).parent_path();
  while (!dir.empty() && !fs::exists(dir, ec) && dir != dir.root_path()) dir = dir.parent_path();
  if (!fs::is_directory(dir, ec))
    throw StoreUnusable("cannot create store " + path + ": " + dir.string() + " is not a directory");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw StoreUnusable("cannot create store " + path + " in " + dir.string() + ": " + errno_text());
}

void create_parent(const std::string& path) {
  std::error_code ec;
  auto parent = fs::path(path).parent_path();
  if (!parent.empty()) fs::create_directories(parent, ec);
  if (ec)
    throw StoreUnusable("cannot create directory " + parent.string() + " for store " + path + ": " +
                        ec.message());
}

// The version through SQLite (which sees a WAL the header does not): newer than the build's, or 0 in a file
// that has tables, is not a store this build may use.
void check_version(sql::Db& db, const std::string& path) {
  const auto v = db.scalar("PRAGMA user_version");
  if (v > schema_version()) throw StoreUnusable(newer_than_build(path, v));
  if (v == 0 && db.scalar("SELECT count(*) FROM sqlite_schema") > 0)
    throw StoreUnusable("file " + path + " is an SQLite database but not a dpiflow store (user_version 0)");
}

// A header that says version 0 belongs to a foreign SQLite file, or to a new store whose first coordinator
// has not checkpointed yet: ask SQLite, with a connection that writes nothing.
void peek_version(const std::string& path) {
  sql::Db db(path, SQLITE_OPEN_READWRITE);
  db.exec("PRAGMA query_only = 1; PRAGMA busy_timeout = 5000");
  check_version(db, path);
}

void set_up_coordinator(sql::Db& db, const std::string& path) {
  db.exec("PRAGMA busy_timeout = 5000");
  check_version(db, path);  // before the switch to WAL, which would change a foreign file
  {
    auto q = db.prepare("PRAGMA journal_mode = WAL");
    std::string jm = q->step() ? q->text(0) : "";
    if (jm != "wal")
      throw StoreUnusable("store " + path + ": cannot switch to WAL mode (journal_mode is '" + jm + "')");
  }
  // synchronous = NORMAL: in WAL mode a commit does not fsync (a machine crash may lose the last commits,
  // never corrupt the file; lost tasks run again), only checkpoints do. A 16 MB page cache holds the
  // indexes a 100,000-task campaign touches (task keys are random, so every batch touches most index
  // pages), and a checkpoint every 4,000 WAL pages (16 MB) instead of 1,000 halves the fsyncs of a large
  // run.
  db.exec(
      "PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON; PRAGMA cache_size = -16000; "
      "PRAGMA wal_autocheckpoint = 4000");
}

}  // namespace

void Store::check_file(const std::string& path, Mode mode) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (!fs::exists(st)) {
    if (mode == Mode::ReadOnly) throw StoreError("no store at " + path);
    check_store_place(path);
    return;
  }
  if (fs::is_directory(st)) throw StoreUnusable("store " + path + " is a directory, not a store file");
  if (!fs::is_regular_file(st)) throw StoreUnusable("store " + path + " is not a regular file");
  if (mode == Mode::Coordinator && ::access(path.c_str(), R_OK | W_OK) != 0)
    throw StoreUnusable("cannot write store " + path + ": " + errno_text());
  if (fs::file_size(path, ec) == 0 && !ec) {
    if (mode == Mode::ReadOnly) throw StoreUnusable("file " + path + " is empty, not a dpiflow store");
    return;  // a coordinator migrates an empty file like a missing one
  }
  const auto v = header_version(path);
  if (v > schema_version()) throw StoreUnusable(newer_than_build(path, v));
  if (v == 0) peek_version(path);
}

namespace sql {
std::unique_ptr<Db> open_reader(const std::string& path) {
  Store::check_file(path, Store::Mode::ReadOnly);
  // Read-write at the SQLite level (read-only if the file is), but never writing: query_only here, and the
  // callers never write. A WAL database opened SQLITE_OPEN_READONLY leaves -wal and -shm behind when it
  // closes; a read-write connection that closes last removes them, so reading leaves the directory as it was.
  auto db = std::make_unique<Db>(path, SQLITE_OPEN_READWRITE);
  db->exec("PRAGMA query_only = 1; PRAGMA busy_timeout = 5000");
  check_version(*db, path);
  const auto v = db->scalar("PRAGMA user_version");
  const auto want = std::int64_t(schema_version());
  if (v == 0) throw StoreUnusable("file " + path + " is an SQLite database but not a dpiflow store");
  if (v < want)
    throw StoreUnusable("store " + path + " has schema version " + std::to_string(v) +
                        ", older than this dpiflow's (" + std::to_string(want) +
                        "); a coordinator command (dpiflow run, dpiflow gc) migrates it");
  return db;
}
}  // namespace sql

std::unique_ptr<Store> Store::open(const std::string& path, Mode mode, const StageRegistry* registry) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->mode = mode;
  impl->registry = registry;
  if (mode == Mode::Coordinator) {
    check_file(path, mode);  // before anything is created next to it
    create_parent(path);
    impl->lock = std::make_unique<CoordinatorLock>(path + ".lock", path);
    impl->db = std::make_unique<sql::Db>(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    auto& db = *impl->db;
    set_up_coordinator(db, path);
    migrate(db);
    if (registry) refresh_stage_schema(db, *registry);
    std::error_code ec;
    fs::create_directories(path + ".artefacts", ec);
    fs::create_directories(path + ".spool", ec);
  } else {
    impl->db = sql::open_reader(path);
  }
  impl->load_catalogue();
  return std::unique_ptr<Store>(new Store(std::move(impl)));
}

const std::string& Store::path() const {
  return impl_->path;
}
std::string Store::artefact_root() const {
  return impl_->path + ".artefacts";
}
std::string Store::spool_dir() const {
  return impl_->path + ".spool";
}

// ---- campaigns --------------------------------------------------------------------------------------------
void Store::register_campaign(const Workflow& wf) {
  impl_->require_coordinator("register_campaign");
  auto& db = *impl_->db;
  const double now = now_unix();
  std::error_code ec;
  auto file = wf.file.empty() ? std::string() : fs::absolute(wf.file, ec).string();
  sql::Transaction txn(db);
  {
    auto q = db.use(
        "INSERT INTO campaign(name, workflow_file, created, last_run) VALUES (?1, ?2, ?3, ?3) "
        "ON CONFLICT(name) DO UPDATE SET workflow_file = excluded.workflow_file, last_run = "
        "excluded.last_run");
    q->bind(1, wf.campaign).bind(2, file).bind(3, now);
    q->run();
  }
  // Membership is the workflow's current task list: a task dropped from the file is no longer referenced (and
  // becomes collectable by gc unless another campaign or task needs it). A run of an unchanged workflow (a
  // resume) finds every member in place and writes nothing: rows are compared, not rewritten. A key's task
  // row and its task_input edges never change (the key is a hash of them), so only new members insert them.
  std::unordered_map<std::string, std::string> members;  // key -> name '\x1f' labels, as stored
  {
    auto q = db.use("SELECT key, name || char(31) || labels FROM campaign_task WHERE campaign = ?");
    q->bind(1, wf.campaign);
    while (q->step()) members.emplace(q->text(0), q->text(1));
  }
  auto ins_task = db.use(
      "INSERT INTO task(key, stage, version, params, created) VALUES (?, ?, ?, ?, ?) ON CONFLICT(key) DO "
      "NOTHING");
  auto ins_member = db.use(
      "INSERT INTO campaign_task(campaign, key, name, labels) VALUES (?1, ?2, ?3, ?4) ON CONFLICT(campaign, "
      "key) DO UPDATE SET name = excluded.name, labels = excluded.labels");
  auto ins_input = db.use(
      "INSERT INTO task_input(key, ordinal, upstream_key, name) VALUES (?, ?, ?, ?) ON CONFLICT DO NOTHING");
  auto del_member = db.use("DELETE FROM campaign_task WHERE campaign = ? AND key = ?");
  // Upstream first (wf.tasks is topologically ordered), so every task_input edge finds its upstream row.
  std::string labels;
  for (const auto& t : wf.tasks) {
    labels = t.labels.is_null() ? std::string("{}") : t.labels.dump();
    auto it = members.find(t.key);
    const bool known = it != members.end();
    if (known) {
      const bool same = it->second.size() == t.name.size() + 1 + labels.size() &&
                        it->second.compare(0, t.name.size(), t.name) == 0 &&
                        it->second.compare(t.name.size() + 1, std::string::npos, labels) == 0;
      members.erase(it);
      if (same) continue;
    } else {
      ins_task->bind(1, t.key).bind(2, t.stage).bind(3, t.version).bind(4, t.params.dump()).bind(5, now);
      ins_task->run();
      ins_task->reset();
      for (std::size_t i = 0; i < t.upstream.size(); ++i) {
        ins_input->bind(1, t.key)
            .bind(2, std::int64_t(i))
            .bind(3, t.upstream[i])
            .bind(4, i < t.upstream_names.size() ? t.upstream_names[i] : std::string());
        ins_input->run();
        ins_input->reset();
      }
    }
    ins_member->bind(1, wf.campaign).bind(2, t.key).bind(3, t.name).bind(4, labels);
    ins_member->run();
    ins_member->reset();
  }
  for (const auto& [key, h] : members) {  // no longer in the workflow
    del_member->bind(1, wf.campaign).bind(2, key);
    del_member->run();
    del_member->reset();
  }
  txn.commit();
}

std::unordered_set<std::string> Store::done_keys(const std::vector<std::string>& keys) {
  auto& db = *impl_->db;
  std::unordered_set<std::string> out;
  if (keys.size() < 256) {
    auto q = db.use("SELECT 1 FROM result WHERE key = ?");
    for (const auto& k : keys) {
      q->bind(1, k);
      if (q->step()) out.insert(k);
      q->reset();
    }
    return out;
  }
  // Many keys: one scan of the result keys into a hash set is cheaper than a lookup per key.
  std::unordered_set<std::string> all;
  {
    auto q = db.use("SELECT key FROM result");
    while (q->step()) all.insert(q->text(0));
  }
  for (const auto& k : keys)
    if (all.count(k)) out.insert(k);
  return out;
}

// ---- attempts ---------------------------------------------------------------------------------------------
namespace {
std::string warnings_json(const std::vector<std::string>& w) {
  return Json(w).dump();
}
void bind_number_or_null(sql::Stmt& s, int i, double v) {
  if (std::isfinite(v))
    s.bind(i, v);
  else
    s.bind_null(i);
}
}  // namespace

std::int64_t Store::begin_attempt(const std::string& key, const AttemptInfo& info) {
  impl_->require_coordinator("begin_attempt");
  auto& db = *impl_->db;
  auto q = db.use(
      "INSERT INTO attempt(key, executor, host, job_id, start, status, dpiflow_version, stage_version, "
      "inputs) VALUES (?, ?, ?, ?, ?, 'running', ?, ?, ?)");
  q->bind(1, key)
      .bind(2, info.executor)
      .bind(3, info.host)
      .bind(4, info.job_id)
      .bind(5, info.start_unix > 0 ? info.start_unix : now_unix())
      .bind(6, info.dpiflow_version)
      .bind(7, info.stage_version);
  if (info.inputs.empty())
    q->bind_null(8);
  else
    q->bind(8, info.inputs);
  try {
    q->run();
  } catch (const StoreError& e) {
    throw StoreError("cannot begin an attempt of task " + key + " (is it registered?): " + e.what());
  }
  return db.last_insert_rowid();
}

std::vector<std::int64_t> Store::begin_attempts(
    const std::vector<std::pair<std::string, AttemptInfo>>& starts) {
  impl_->require_coordinator("begin_attempts");
  std::vector<std::int64_t> ids;
  ids.reserve(starts.size());
  sql::Transaction txn(*impl_->db);
  for (const auto& [key, info] : starts) ids.push_back(begin_attempt(key, info));
  txn.commit();
  return ids;
}

void Store::end_attempt(std::int64_t attempt, const AttemptInfo& info) {
  impl_->require_coordinator("end_attempt");
  if (info.status == AttemptStatus::Running || info.status == AttemptStatus::Ok)
    throw StoreError(std::string("end_attempt with status '") + to_string(info.status) +
                     "': an attempt ends ok only through ingest");
  auto& db = *impl_->db;
  auto q = db.use(
      "UPDATE attempt SET \"end\" = ?, status = ?, error = ?, wall_s = ?, cpu_s = ?, peak_rss_mb = ?, "
      "job_id = CASE WHEN ? = '' THEN job_id ELSE ? END, warnings = ? WHERE id = ?");
  q->bind(1, info.end_unix > 0 ? info.end_unix : now_unix())
      .bind(2, to_string(info.status))
      .bind(3, info.error);
  bind_number_or_null(*q, 4, info.wall_s);
  bind_number_or_null(*q, 5, info.cpu_s);
  bind_number_or_null(*q, 6, info.peak_rss_mb);
  q->bind(7, info.job_id).bind(8, info.job_id).bind(9, warnings_json(info.warnings)).bind(10, attempt);
  q->run();
  if (db.changes() != 1) throw StoreError("end_attempt: no attempt with id " + std::to_string(attempt));
}

std::vector<LostAttempt> Store::running_attempts() {
  auto& db = *impl_->db;
  std::vector<LostAttempt> out;
  auto q = db.use(
      "SELECT id, key, executor, job_id, coalesce(inputs, ''), start FROM attempt WHERE status = 'running' "
      "ORDER BY id");
  while (q->step())
    out.push_back({q->integer(0), q->text(1), q->text(2), q->text(3), q->text(4), q->real(5)});
  return out;
}

std::vector<LostAttempt> Store::close_lost_attempts(const std::vector<std::int64_t>& keep) {
  impl_->require_coordinator("close_lost_attempts");
  auto& db = *impl_->db;
  std::vector<LostAttempt> out;
  const std::unordered_set<std::int64_t> kept(keep.begin(), keep.end());
  sql::Transaction txn(db);
  for (auto& a : running_attempts()) {
    if (kept.count(a.attempt)) continue;
    auto q = db.use(
        "UPDATE attempt SET status = 'lost', \"end\" = ?, "
        "error = CASE WHEN error = '' THEN 'the coordinator ended while the attempt was running' ELSE error "
        "END WHERE id = ?");
    q->bind(1, now_unix()).bind(2, a.attempt);
    q->run();
    out.push_back(std::move(a));
  }
  txn.commit();
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.attempt < b.attempt; });
  return out;
}

void Store::set_job_ids(const std::vector<std::pair<std::int64_t, std::string>>& ids) {
  impl_->require_coordinator("set_job_ids");
  auto& db = *impl_->db;
  sql::Transaction txn(db);
  for (const auto& [attempt, job] : ids) {
    auto q = db.use("UPDATE attempt SET job_id = ? WHERE id = ?");
    q->bind(1, job).bind(2, attempt);
    q->run();
  }
  txn.commit();
}

// ---- reading ----------------------------------------------------------------------------------------------
namespace {
Json cell(const sql::Stmt& s, int c) {
  switch (s.type(c)) {
    case SQLITE_INTEGER:
      return Json(s.integer(c));
    case SQLITE_FLOAT:
      return Json(s.real(c));
    case SQLITE_NULL:
      return Json(nullptr);
    default:
      return Json(s.text(c));
  }
}
}  // namespace

std::optional<StoredResult> Store::load(const std::string& key) {
  auto& db = *impl_->db;
  StoredResult out;
  {
    auto q = db.use(
        "SELECT task.stage, task.version, task.params, result.result, artefact.path, result.attempt, "
        "result.inputs FROM result JOIN task ON task.key = result.key LEFT JOIN artefact ON artefact.key = "
        "result.key WHERE result.key = ?");
    q->bind(1, key);
    if (!q->step()) return std::nullopt;
    out.key = key;
    out.stage = q->text(0);
    out.version = q->text(1);
    out.params = Json::parse(q->text(2));
    out.result = Json::parse(q->text(3));
    if (!q->is_null(4)) out.artefact_dir = (fs::path(artefact_root()) / q->text(4)).string();
    if (!q->is_null(5)) out.attempt = q->integer(5);
    if (!q->is_null(6)) out.inputs = q->text(6);
  }
  auto it = impl_->by_stage.find(out.stage);
  if (it != impl_->by_stage.end()) {
    for (const TableMeta* t : it->second) {
      std::string sel = "SELECT ";
      Rows rows;
      for (std::size_t i = 0; i < t->columns.size(); ++i) {
        sel += (i ? ", " : "") + sql::quote_ident(t->columns[i].name);
        rows.columns.push_back(t->columns[i].name);
      }
      if (t->columns.empty()) sel += "\"row\"";
      sel += " FROM " + sql::quote_ident(t->name) + " WHERE \"key\" = ? ORDER BY \"row\"";
      auto q = db.use(sel);
      q->bind(1, key);
      while (q->step()) {
        Json r = Json::array();
        for (int c = 0; c < int(t->columns.size()); ++c) r.push_back(cell(*q, c));
        rows.data.push_back(std::move(r));
      }
      if (!rows.data.empty()) out.tables.emplace(t->name, std::move(rows));
    }
  }
  return out;
}

std::vector<StageCounts> Store::status(const std::string& campaign) {
  auto& db = *impl_->db;
  // Latest attempt per task decides running/failed; lost and cancelled attempts are re-run by the next
  // `dpiflow run`, so their tasks count as pending. A stored result is `done` if its ok attempt started at or
  // after the campaign's last_run (set when `dpiflow run` starts), else `cached`. Stages in pipeline order
  // (first registration).
  auto q = db.use(R"sql(
WITH ks AS (SELECT ct.key, min(ct.rowid) AS ord, max(c.last_run) AS last_run
            FROM campaign_task ct JOIN campaign c ON c.name = ct.campaign
            WHERE ?1 = '' OR ct.campaign = ?1 GROUP BY ct.key),
last AS (SELECT key, max(id) AS id FROM attempt WHERE key IN (SELECT key FROM ks) GROUP BY key)
SELECT task.stage, count(*),
       sum(result.key IS NOT NULL AND coalesce(ok.start, result.created) >= ks.last_run),
       sum(result.key IS NOT NULL AND coalesce(ok.start, result.created) < ks.last_run),
       sum(result.key IS NULL AND attempt.status = 'running'),
       sum(result.key IS NULL AND attempt.status IN ('failed', 'timeout'))
FROM ks JOIN task ON task.key = ks.key
LEFT JOIN result ON result.key = ks.key
LEFT JOIN attempt ok ON ok.id = result.attempt
LEFT JOIN last ON last.key = ks.key
LEFT JOIN attempt ON attempt.id = last.id
GROUP BY task.stage ORDER BY min(ks.ord))sql");
  q->bind(1, campaign);
  std::vector<StageCounts> out;
  while (q->step()) {
    StageCounts c;
    c.stage = q->text(0);
    c.total = int(q->integer(1));
    c.done = int(q->integer(2));
    c.cached = int(q->integer(3));
    c.running = int(q->integer(4));
    c.failed = int(q->integer(5));
    c.pending = c.total - c.done - c.cached - c.running - c.failed;
    out.push_back(c);
  }
  return out;
}

std::optional<double> Store::median_wall_s(const std::string& stage) {
  auto& db = *impl_->db;
  auto q = db.use(
      "SELECT attempt.wall_s FROM attempt JOIN task ON task.key = attempt.key "
      "WHERE task.stage = ? AND attempt.status = 'ok' AND attempt.wall_s IS NOT NULL ORDER BY "
      "attempt.wall_s");
  q->bind(1, stage);
  std::vector<double> v;
  while (q->step()) v.push_back(q->real(0));
  if (v.empty()) return std::nullopt;
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<StoredResult> Store::tasks_of_stage(const std::string& stage, bool with_results) {
  auto& db = *impl_->db;
  auto q = db.use(
      "SELECT task.key, task.version, task.params, result.result, artefact.path FROM task "
      "LEFT JOIN result ON result.key = task.key LEFT JOIN artefact ON artefact.key = task.key "
      "WHERE task.stage = ? ORDER BY task.rowid");
  q->bind(1, stage);
  std::vector<StoredResult> out;
  while (q->step()) {
    StoredResult r;
    r.key = q->text(0);
    r.stage = stage;
    r.version = q->text(1);
    r.params = Json::parse(q->text(2));
    if (with_results) {
      if (!q->is_null(3)) r.result = Json::parse(q->text(3));
      if (!q->is_null(4)) r.artefact_dir = (fs::path(artefact_root()) / q->text(4)).string();
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::unordered_map<std::string, ResultIdentity> Store::result_identities(
    const std::vector<std::string>& keys) {
  auto& db = *impl_->db;
  std::unordered_map<std::string, ResultIdentity> out;
  auto q = db.use("SELECT attempt, inputs FROM result WHERE key = ?");
  for (const auto& k : keys) {
    q->bind(1, k);
    if (q->step()) {
      ResultIdentity id;
      if (!q->is_null(0)) id.attempt = q->integer(0);
      if (!q->is_null(1)) id.inputs = q->text(1);
      out.emplace(k, std::move(id));
    }
    q->reset();
  }
  return out;
}

std::unordered_map<std::string, std::string> Store::partial_results(const std::vector<std::string>& keys) {
  // Partial results are rare: one scan of them, then the filter.
  std::unordered_map<std::string, std::string> all, out;
  auto q = impl_->db->use("SELECT key, inputs FROM result WHERE inputs IS NOT NULL");
  while (q->step()) all.emplace(q->text(0), q->text(1));
  if (all.empty()) return out;
  for (const auto& k : keys)
    if (auto it = all.find(k); it != all.end()) out.emplace(k, it->second);
  return out;
}

}  // namespace dpiflow::store
