// The "slurm" executor: ready tasks go to a Slurm cluster as job arrays (docs/running.md, "On a cluster").
//
//   submit: jobs are buffered for `gather_s` (so that tasks becoming ready together share an array), grouped
//           by their SlurmPolicy, packed `pack` per array element, chunked to the cluster's MaxArraySize
//   each element: `dpiflow worker` on its tasks' input documents in the spool (a shared file system); it
//           writes each result file there, as in the local pool; only the coordinator writes SQLite
//   poll:   a result file ends a job; squeue (every `queue_interval_s`) finds elements gone without one, and
//           scontrol / sacct say why (timeout, out of memory, node failure, cancelled, exit status)
//   adopt:  attempts of an earlier coordinator still in the queue are tracked again, never resubmitted
#pragma once
#include <chrono>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "engine/run/documents.hpp"
#include "engine/run/executor.hpp"
#include "engine/run/slurm_client.hpp"

namespace dpiflow::run {

// What an element's end state means for the task it did not finish (and whether a retry asks for more).
struct SlurmVerdict {
  EventKind kind = EventKind::Crashed;
  std::string what;
  bool timeout = false, out_of_memory = false;
};
SlurmVerdict classify_end(const SlurmEnd& end);

struct SlurmExecutorOptions {
  std::string spool;  // the store's spool directory: must be on a file system the compute nodes share
  std::string exe;    // the dpiflow binary the elements run (an absolute path the nodes can reach)
  std::vector<std::string> extra_args;  // global options for `dpiflow worker` (e.g. --log-level)
  std::string job_name = "dpiflow";     // prefix of the arrays' --job-name
  std::size_t max_in_flight = 100000;   // jobs queued or running at once, at most
  int max_array_size = 0;               // 0 = the cluster's MaxArraySize
  double gather_s = 1.0;                // how long submitted jobs wait for others to share their array
  double queue_interval_s = 2.0;        // squeue at most this often
  bool detach = false;                  // cancel_all leaves the jobs running (a later run adopts them)
};

class SlurmExecutor : public Executor {
 public:
  explicit SlurmExecutor(SlurmExecutorOptions opt, SlurmClient client = {});
  std::string name() const override { return "slurm"; }
  std::size_t free_slots() const override;
  void submit(std::vector<Job> batch) override;
  std::vector<Event> poll(double wait_s) override;
  std::size_t running() const override { return inflight_.size() + pending_.size(); }
  std::vector<Event> cancel_all() override;
  std::vector<std::pair<std::int64_t, std::string>> take_job_ids() override;
  std::vector<std::string> alive(const std::vector<std::string>& job_ids) override;
  void adopt(const std::vector<Adopted>& jobs) override;
  std::string summary() const override;

  std::size_t sbatch_calls() const { return sbatch_calls_; }

 private:
  struct InFlight {
    std::string key;
    std::int64_t attempt = 0;
    std::string element;  // "ARRAY_INDEX"
    std::string tag;      // names the array's files in <spool>/slurm ("" if unknown)
    SpoolPaths paths;
    double retry_time_factor = 1, retry_mem_factor = 1;
    std::chrono::steady_clock::time_point gone{};  // left the queue "COMPLETED" without a result file yet
  };
  void send_pending();
  void send_group(std::vector<Job>& jobs);
  std::vector<Event> check_results();
  std::vector<Event> check_queue();
  Event finished(InFlight& f);
  Event ended(InFlight& f, const SlurmEnd& end);
  std::vector<std::string> arrays() const;
  std::string out_file(const std::string& tag, const std::string& element) const;

  SlurmExecutorOptions opt_;
  SlurmClient client_;
  std::vector<Job> pending_;
  std::vector<Event> early_;  // jobs that could not be submitted (sbatch failed), reported by poll
  std::chrono::steady_clock::time_point pending_since_{};
  std::map<std::int64_t, InFlight> inflight_;  // by attempt
  std::vector<std::pair<std::int64_t, std::string>> new_ids_;
  std::map<std::string, double> time_factor_, mem_factor_;  // key -> raise for its next attempt
  std::chrono::steady_clock::time_point last_queue_{}, last_results_{};
  std::map<std::string, SlurmQueueEntry> seen_;  // the last squeue answer
  std::set<std::string> tags_;                   // arrays whose files are in <spool>/slurm
  void remove_done_arrays();
  int array_size_ = 0;
  std::size_t sbatch_calls_ = 0, elements_ = 0, tasks_ = 0, adopted_ = 0;
};

}  // namespace dpiflow::run
