// The "local" executor: a pool of long-lived `dpiflow worker` child processes (fork + exec, each its own
// process group), fed over pipes with the worker protocol (docs/running.md). A worker that dies or exceeds a
// task's timeout is killed with its whole process group and replaced on the next submit.
#pragma once
#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

#include "engine/run/documents.hpp"
#include "engine/run/executor.hpp"

namespace dpiflow::run {

struct LocalExecutorOptions {
  std::size_t slots = 1;  // concurrent tasks (= workers)
  std::string spool;      // the store's spool directory
  // the dpiflow binary the workers run. /proc/self/exe (the default) is the coordinator's own image, also
  // after the file it was started from is rebuilt or replaced: every task of a run runs the code whose
  // stage versions key its results
  std::string exe = "/proc/self/exe";
  std::string argv0;                    // the workers' argv[0] (what `ps` shows); "" = exe
  std::vector<std::string> extra_args;  // global options passed to `dpiflow worker` (e.g. --log-level)
};

class LocalExecutor : public Executor {
 public:
  explicit LocalExecutor(LocalExecutorOptions opt);
  ~LocalExecutor() override;
  LocalExecutor(const LocalExecutor&) = delete;
  LocalExecutor& operator=(const LocalExecutor&) = delete;

  std::string name() const override { return "local"; }
  std::size_t free_slots() const override;
  void submit(std::vector<Job> batch) override;
  std::vector<Event> poll(double wait_s) override;
  std::size_t running() const override;
  std::vector<Event> cancel_all() override;

  std::size_t workers_started() const { return started_; }  // incl. replacements (tests)
  std::vector<pid_t> worker_pids() const;                   // live workers (tests)

 private:
  struct Worker {
    pid_t pid = -1;
    int to = -1, from = -1;
    bool busy = false;
    std::string key;
    std::int64_t attempt = 0;
    double timeout_s = 0;
    SpoolPaths paths;
    std::chrono::steady_clock::time_point start;
    std::string buf;
  };
  bool spawn(Worker& w, std::string* error);
  void kill_and_reap(Worker& w, int* status);
  void close_fds(Worker& w);
  Event ended(Worker& w, EventKind kind, const std::string& why);
  Event finished(Worker& w);
  bool send(Worker& w, const std::string& line);

  LocalExecutorOptions opt_;
  std::vector<Worker> workers_;
  std::size_t started_ = 0;
};

// "exit status 3", "killed by signal 9 (SIGKILL)": for attempt error messages.
std::string describe_wait_status(int status);

}  // namespace dpiflow::run
