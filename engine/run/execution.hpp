// One `Scheduler::run`: the tasks' states and the steps that move them (private to engine/run).
//
//   start: cached results count, partial ones wait for their inputs, the rest wait or are ready
//   loop:  submit ready tasks -> handle executor events -> flush finished ones to the store in batches ->
//          their dependents become ready; a failure propagates (skips dependents beyond a fan-in's tolerance)
//   stop:  SIGINT/SIGTERM cancels what runs and flushes what finished
#pragma once
#include <chrono>
#include <cstdint>
#include <queue>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "engine/run/run_graph.hpp"
#include "engine/run/scheduler.hpp"

namespace dpiflow::run {

class Execution {
 public:
  Execution(const Workflow& wf, const StageRegistry& registry, RunStore& store,
            const std::map<std::string, Executor*>& executors, const SchedulerOptions& opt,
            RunSummary& summary, const std::vector<store::LostAttempt>& alive = {});
  void run();  // fills the summary's counts (not its wall time)

 private:
  enum class St : std::uint8_t { Waiting, Ready, Running, Ingesting, Done, Cached, Failed, Skipped };
  struct TaskState {
    St st = St::Waiting;
    std::uint8_t exec = 0;       // index into execs_
    std::uint16_t attempts = 0;  // attempts started in this run
    std::int32_t waiting = 0;    // upstream tasks not yet available
    std::int32_t failed_up = 0;  // upstream tasks failed or skipped
    std::int64_t attempt = 0;    // current attempt id
    double start_unix = 0;
  };
  using Ranked = std::pair<std::uint32_t, std::uint32_t>;  // (rank, task)
  using ReadyQueue = std::priority_queue<Ranked, std::vector<Ranked>, std::greater<>>;
  static constexpr std::uint8_t kNoExec = 255;

  // start
  void name_tasks();
  void classify();
  bool adopt(std::uint32_t i);
  // moving tasks
  std::int32_t tolerance(std::uint32_t i) const;
  std::string inputs_now(std::uint32_t i);
  void make_ready(std::uint32_t i);
  void release(std::uint32_t u);
  void release_reused();
  void propagate();
  void fail_for_good(std::uint32_t i, const std::string& error);
  // running
  store::AttemptInfo base_info(std::uint32_t i, store::AttemptStatus st) const;
  Job build_job(std::uint32_t i);  // also sets given_[i] from the results it loads
  void submit_ready();
  void record_job_ids(std::size_t e);
  void handle(Event& ev);
  void handle_finished(std::uint32_t i, Event& ev);
  void flush();
  bool pool(std::uint32_t i) const {
    return state_[i].exec != kNoExec && exec_names_[state_[i].exec] != "inline";
  }
  void loop();
  void interrupt();
  void count_not_run();
  ProgressCounts counts() const;

  const Workflow& wf_;
  const StageRegistry& registry_;
  RunStore& store_;
  const SchedulerOptions& opt_;
  RunSummary& summary_;
  const std::size_t n_;
  const std::string spool_;
  RunGraph graph_;
  std::vector<std::string> exec_names_;
  std::vector<Executor*> execs_;

  std::vector<TaskState> state_;
  std::vector<const StageSpec*> specs_;
  std::vector<std::uint32_t> task_name_;  // index into summary_.names
  std::vector<std::string> provisional_;  // a stored partial result's inputs, until the task is ready
  std::vector<std::string> given_;        // the inputs record of the task's running attempt
  std::vector<ReadyQueue> ready_;
  std::vector<std::uint32_t> failed_now_;  // tasks failed or skipped, whose dependents propagate() visits
  std::vector<std::uint32_t> reused_now_;  // partial results found valid, whose dependents to release
  std::size_t n_local_ = 0;                // of n_running_, in the local pool (bounded by -j)
  std::size_t n_running_ = 0, n_done_ = 0, n_cached_ = 0, n_failed_ = 0, n_skipped_ = 0;
  Progress progress_;

  std::vector<store::FinishedTask> batch_;
  std::vector<std::uint32_t> batch_idx_;
  std::chrono::steady_clock::time_point batch_first_{};
  std::unordered_map<std::string, std::uint32_t> running_idx_;  // key -> task, for events
  std::unordered_map<std::string, store::LostAttempt> alive_;   // key -> its attempt a cluster still runs
  std::vector<std::vector<Adopted>> adopted_;                   // per executor
};

}  // namespace dpiflow::run
