// The coordinator's loop: a Workflow's DAG, the store's cache, executors, and the run summary.
//
//   reconcile the spool (lost attempts whose result file is valid are ingested, not recomputed)
//   -> done_keys (one query) -> run only the rest, at most `jobs` at a time, upstream first
//   -> finished tasks ingested in batches (each task's rows commit together) -> dependents become ready
//   -> a failed task skips its dependents (a fan-in tolerates up to upstream - min_inputs failed inputs)
//   -> SIGINT/SIGTERM: stop submitting, cancel what runs, flush what finished, report "interrupted".
#pragma once
#include <map>
#include <set>
#include <string>
#include <vector>

#include "engine/core/registry.hpp"
#include "engine/run/executor.hpp"
#include "engine/run/progress.hpp"
#include "engine/run/run_store.hpp"
#include "engine/workflow.hpp"

namespace dpiflow::run {

struct SchedulerOptions {
  std::size_t jobs = 0;         // concurrent tasks of the local pool; 0 = number of cores
  std::set<std::string> rerun;  // stage or task names to recompute although cached (and their dependents)
  ProgressMode progress = ProgressMode::Auto;
  std::size_t ingest_batch = 1000;  // finished tasks per store transaction, at most
  double ingest_interval_s = 0.05;  // ... or this long after the first of the batch finished
  std::string host;                 // "" = gethostname()
};

struct NameSummary {
  std::string name;
  std::size_t total = 0, cached = 0, done = 0, failed = 0, skipped = 0, not_run = 0;
  std::size_t failed_attempts = 0;  // incl. ones that were retried successfully
};

struct TaskFailure {
  std::string name, key, error;
};

struct RunSummary {
  std::vector<NameSummary> names;  // in workflow order
  NameSummary total;
  std::vector<TaskFailure> failures;  // tasks that failed for good (not the skipped ones)
  std::size_t reconciled = 0;         // results of lost attempts found in the spool and ingested
  std::size_t lost = 0;               // attempts left running by a dead coordinator, closed as lost
  std::size_t adopted = 0;            // attempts of an earlier coordinator still queued, tracked by this run
  std::vector<std::string> notes;     // the executors' lines for the summary (Slurm: sbatch calls...)
  bool interrupted = false;
  double wall_s = 0;
  int exit_code() const;       // 0 ok, 1 failed or skipped tasks, 130 interrupted (engine/cli/commands.hpp)
  std::string format() const;  // the table printed at the end of `dpiflow run`
};

class Scheduler {
 public:
  // `executors` by name ("local", "inline"); a task whose policy names another executor fails with a message.
  Scheduler(const Workflow& wf, const StageRegistry& registry, RunStore& store,
            std::map<std::string, Executor*> executors, SchedulerOptions opt);
  RunSummary run();

 private:
  std::vector<store::LostAttempt> alive_attempts();
  const Workflow& wf_;
  const StageRegistry& registry_;
  RunStore& store_;
  std::map<std::string, Executor*> executors_;
  SchedulerOptions opt_;
};

// The spool at start-up: for each lost attempt, a valid finished result file is ingested (returns how many);
// then every leftover file of earlier attempts (half-written *.tmp, inputs, scratch) is removed, except those
// of `alive` attempts (still queued in a cluster) and the Slurm executor's own folder while any are alive.
std::size_t reconcile_spool(RunStore& store, const std::vector<store::LostAttempt>& lost,
                            const std::string& host, const std::vector<store::LostAttempt>& alive = {});

}  // namespace dpiflow::run
