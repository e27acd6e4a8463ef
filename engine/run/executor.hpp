// How the scheduler hands tasks to whatever runs them, and learns how they ended.
//
// The interface is batch-oriented on purpose: a future Slurm executor submits a whole batch as one job array
// and polls a shared spool for result files; the local pool and the inline executor fit the same shape.
// Executors never touch the store: the coordinator (scheduler) is the only writer.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/campaign.hpp"
#include "engine/core/stage.hpp"

namespace dpiflow::run {

// One attempt of one task, as handed to an executor.
struct Job {
  std::string key;
  std::int64_t attempt = 0;  // the store's attempt id (unique, so spool names never collide)
  const StageSpec* spec = nullptr;
  StageInput input;      // work_dir and artefact_dir already set (inside the attempt's spool directory)
  Json labels;           // for the input document (name/labels travel with the task)
  std::string name;      // workflow task name
  double timeout_s = 0;  // 0 = none
  SlurmPolicy slurm;     // the Slurm executor's part of the task's policy
};

// An attempt a cluster still runs for an earlier coordinator, handed to the executor that adopts it.
struct Adopted {
  std::string key;
  std::int64_t attempt = 0;
  std::string job_id;
};

enum class EventKind {
  Finished,   // the stage returned; `output` (inline) or the result file (`result_path`) holds what it
              // returned
  Failed,     // the stage reported failure (exception, StageError, non-finite result...): `error`
  Crashed,    // the process running it died (signal, exit, OOM): `error` has the status and the stderr tail
  Timeout,    // killed after exceeding the task's timeout
  Cancelled,  // killed because the run is stopping
};

struct Event {
  std::string key;
  std::int64_t attempt = 0;
  EventKind kind = EventKind::Finished;
  std::optional<StageOutput> output;  // inline executor: the output directly
  std::string result_path;            // pool/Slurm: a validated result file to ingest
  std::string artefact_dir;           // attempt's artefact directory ("" = none written)
  std::string error;
  bool retryable =
      true;  // false for a deterministic stage error (StageError): retrying would fail the same way
  double wall_s = 0, cpu_s = 0, peak_rss_mb = 0;
  std::string job_id;  // pid of the worker, Slurm job id...
  std::vector<std::string> warnings;
};

// An executor that cannot work now (no Slurm controller answers): the run stops before it changes anything.
class ExecutorUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Executor {
 public:
  virtual ~Executor() = default;
  virtual std::string name() const = 0;
  // How many more jobs it accepts now (the scheduler never submits more).
  virtual std::size_t free_slots() const = 0;
  virtual void submit(std::vector<Job> batch) = 0;
  // Events of jobs that ended; waits at most `wait_s` for the first one (0 = do not wait).
  virtual std::vector<Event> poll(double wait_s) = 0;
  virtual std::size_t running() const = 0;
  // Stop everything in flight (kill children); returns a Cancelled event for each. An executor whose jobs
  // outlive the coordinator may leave them running instead (Slurm with --detach) and return no event.
  virtual std::vector<Event> cancel_all() = 0;

  // Batch schedulers only. The ids of jobs submitted since the last call (attempt, job id): the coordinator
  // records them with their attempts, so a later coordinator can adopt them.
  virtual std::vector<std::pair<std::int64_t, std::string>> take_job_ids() { return {}; }
  // Of these job ids (recorded by an earlier coordinator), the ones still queued or running.
  virtual std::vector<std::string> alive(const std::vector<std::string>& /*job_ids*/) { return {}; }
  // Track jobs of an earlier coordinator as if submitted by this one (their events come from poll).
  virtual void adopt(const std::vector<Adopted>& /*jobs*/) {}
  // One line for the run summary ("" = nothing to say).
  virtual std::string summary() const { return ""; }
};

}  // namespace dpiflow::run
