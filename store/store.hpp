// The SQLite store of a campaign (or of many campaigns sharing one file). Only the coordinator writes it.
//
// Schema (docs/store.md): campaign, task (key, stage, version, canonical params), campaign_task, task_input,
// attempt, result (key -> JSON), one typed table per TableSpec the stages declare, and one view per ViewSpec.
// WAL mode, STRICT tables, foreign keys on, prepared statements only, migrations by PRAGMA user_version.
//
// THIS HEADER IS THE CONTRACT between the store and the scheduler. The store's owner may add to it; changing
// a signature means telling the scheduler's owner.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "engine/core/campaign.hpp"
#include "engine/core/json.hpp"
#include "engine/core/registry.hpp"
#include "engine/core/stage.hpp"

namespace dpiflow::store {

// Another coordinator holds the store. what() names it: "store results/x.sqlite is in use by dpiflow run
// (pid 1234 on host vm, since 2026-12-12 08:01:02 UTC)".
class StoreBusy : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// Any other store problem (corrupt file, failed migration, constraint violation); what() says which.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// The store file or its place cannot be used, through no fault of dpiflow: a directory, a file that is not
// SQLite or not a dpiflow store, a schema version this build cannot read, a directory where the store or its
// lock cannot be created, a full or failing disk. what() names the file (exit code 4 in the CLI).
class StoreUnusable : public StoreError {
 public:
  using StoreError::StoreError;
};

enum class AttemptStatus { Running, Ok, Failed, Timeout, Cancelled, Lost };
const char* to_string(AttemptStatus s);

struct AttemptInfo {
  std::string executor;  // local, inline, slurm
  std::string host;
  std::string job_id;  // pid or Slurm job id, "" if none
  double start_unix = 0;
  double end_unix = 0;
  AttemptStatus status = AttemptStatus::Running;
  std::string error;  // message; for a crash, exit status and the tail of stderr
  double wall_s = 0;
  double cpu_s = 0;
  double peak_rss_mb = 0;
  std::string dpiflow_version;
  std::string stage_version;
  std::vector<std::string> warnings;
  // The upstream results the attempt was given, when they are not the complete set its key names: JSON
  // {"of": N, "used": ["KEY@ATTEMPT", ...]} (docs/canonical-form.md, "Partial results"). "" = every declared
  // input, each itself complete. Written by begin_attempt; ingest copies it to the result.
  std::string inputs;
};

struct FinishedTask {
  std::string key;
  std::int64_t attempt = 0;  // from begin_attempt
  StageOutput output;  // validated by the store against the stage's TableSpecs (unknown table/column: error)
  AttemptInfo info;    // status Ok
  std::string
      artefact_src;  // directory written by the worker; moved into the store's artefact area ("" = none)
};

// An attempt the store records as running (left so by a coordinator that ended, or still in a cluster).
struct LostAttempt {
  std::int64_t attempt = 0;
  std::string key;
  std::string executor;  // local, slurm...
  std::string job_id;    // "" if none recorded (a Slurm attempt: ARRAY_ELEMENT, e.g. "4711_3")
  std::string inputs;    // AttemptInfo::inputs
  double start_unix = 0;
};

struct StoredResult {
  std::string key, stage, version;
  Json params;
  Json result;
  std::map<std::string, Rows> tables;
  std::string artefact_dir;  // "" if none
  std::int64_t attempt = 0;  // the attempt that produced the result (0 if unknown)
  std::string inputs;        // "" = computed from its complete inputs; else AttemptInfo::inputs
};

// Which result a key holds: the attempt that produced it and, for a partial result, the inputs it was
// computed from (AttemptInfo::inputs; "" = complete).
struct ResultIdentity {
  std::int64_t attempt = 0;
  std::string inputs;
  bool partial() const { return !inputs.empty(); }
};

// Per stage, a partition of its tasks: total = done + cached + running + failed + pending (docs/cli.md).
// done: a result is stored and its ok attempt started during the campaign's latest `dpiflow run` (the one
// running now, or the last one); cached: a result is stored that was computed before it (by an earlier run
// or by another campaign sharing the store). Without a campaign, the latest run of any campaign holding the
// task decides.
struct StageCounts {
  std::string stage;
  int total = 0, done = 0, cached = 0, running = 0, failed = 0, pending = 0;
};

// What `gc` removed (or would remove, with dry_run).
struct GcReport {
  std::vector<std::string> keys;  // tasks removed
  std::int64_t results = 0, rows = 0, attempts = 0, artefacts = 0;
  std::int64_t orphan_dirs = 0;  // artefact directories without a task (e.g. after a crash mid-ingest)
  std::uint64_t artefact_bytes = 0;
};

// The schema version this build writes (PRAGMA user_version after migration).
int schema_version();

class Store {
 public:
  enum class Mode { Coordinator, ReadOnly };
  // Coordinator: create the file if missing, take the exclusive coordinator lock (StoreBusy if held),
  // migrate, create/refresh the typed tables and views of every stage in `registry`. ReadOnly: open an
  // existing store with a read-only connection (SQLITE_OPEN_READONLY + PRAGMA query_only); works while a
  // coordinator runs.
  static std::unique_ptr<Store> open(const std::string& path, Mode mode,
                                     const StageRegistry* registry = nullptr);
  // The checks `open` makes before it creates anything next to `path` (lock, -wal, -shm, directories): a
  // missing file (ReadOnly: StoreError "no store at PATH"; Coordinator: its directory must be creatable),
  // not a regular file, not an SQLite file, a schema version in the file header newer than this build's
  // (ReadOnly: an empty file too). Throws StoreUnusable naming the file; for users of other connections.
  static void check_file(const std::string& path, Mode mode);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const std::string& path() const;
  std::string artefact_root() const;  // "<path>.artefacts"
  std::string spool_dir() const;      // "<path>.spool": where workers write result files

  // ---- coordinator ---------------------------------------------------------------------------------------
  // Campaign row, task rows (insert if new), campaign membership and task_input edges: one transaction.
  void register_campaign(const Workflow& wf);
  // Which of `keys` have a stored result (a cache hit, unless the result is partial).
  std::unordered_set<std::string> done_keys(const std::vector<std::string>& keys);
  std::int64_t begin_attempt(const std::string& key, const AttemptInfo& info);
  // The same for many tasks in one transaction (one commit instead of one per task); ids in input order.
  std::vector<std::int64_t> begin_attempts(const std::vector<std::pair<std::string, AttemptInfo>>& starts);
  void end_attempt(std::int64_t attempt, const AttemptInfo& info);  // for failed/timeout/cancelled/lost
  // Result + typed rows + attempt Ok for each task; one transaction for the batch, all or nothing.
  // Throws StoreError naming the task, table, column and row of the first problem; nothing is written then,
  // and every artefact_src is still where it was. A key that already has a result (run --rerun) is replaced.
  void ingest(std::vector<FinishedTask>& batch);
  // The check ingest applies to one task, without writing: "" if it would be accepted, else the reason. Lets
  // the scheduler find the bad task of a refused batch and ingest the others.
  std::string validate(const FinishedTask& task);
  // Attempts left Running by a coordinator that died: mark them Lost and return them (for spool
  // reconciliation).
  // `keep`: attempts still alive elsewhere (Slurm jobs the coordinator adopts) stay running.
  std::vector<LostAttempt> close_lost_attempts(const std::vector<std::int64_t>& keep = {});
  // Every attempt recorded as running (before close_lost_attempts decides which are lost).
  std::vector<LostAttempt> running_attempts();
  // The executor's ids of attempts that began (Slurm: the array element), one transaction.
  void set_job_ids(const std::vector<std::pair<std::int64_t, std::string>>& ids);

  // ---- reading (both modes) ------------------------------------------------------------------------------
  std::optional<StoredResult> load(const std::string& key);  // nullopt if no result
  // The stored results among `keys` (keys without a result are absent).
  std::unordered_map<std::string, ResultIdentity> result_identities(const std::vector<std::string>& keys);
  // The partial results among `keys`: key -> the inputs it was computed from (ResultIdentity::inputs).
  std::unordered_map<std::string, std::string> partial_results(const std::vector<std::string>& keys);
  std::vector<StageCounts> status(const std::string& campaign);  // "" = all campaigns
  // Median wall seconds of ok attempts of a stage (for `plan` estimates); nullopt if none.
  std::optional<double> median_wall_s(const std::string& stage);
  // Every stored task of a stage (key, version, params), for `plan` to find a cached neighbour and diff it.
  // with_results: also fill `result` (null where the task has none) and artefact_dir; typed rows not loaded.
  std::vector<StoredResult> tasks_of_stage(const std::string& stage, bool with_results = false);

  // ---- maintenance (coordinator) -------------------------------------------------------------------------
  // Delete tasks that no campaign references and that no referenced task needs (transitively), with their
  // results, rows, attempts and artefacts, plus orphaned artefact directories. dry_run: only report.
  GcReport gc(bool dry_run);

 private:
  struct Impl;
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dpiflow::store
