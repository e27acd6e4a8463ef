// The run's progress: a live line on a terminal (done/total, cached, running, failed, ETA), a log line every
// few seconds otherwise, nothing with --quiet.
#pragma once
#include <chrono>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace dpiflow::run {

enum class ProgressMode { Auto, Live, Log, Quiet };

struct ProgressCounts {
  std::size_t total = 0, done = 0, cached = 0, running = 0, failed = 0, skipped = 0;
};

class Progress {
 public:
  Progress(ProgressMode mode, std::size_t jobs, double log_interval_s = 5.0);
  // Called often; draws at most every 0.1 s (live) or log_interval_s (log).
  void update(const ProgressCounts& c, bool force = false);
  // The ETA counts, per stage, the tasks still to run (expect when a task will run, settled when it is done,
  // failed or skipped) times that stage's median wall time: of this run's finished tasks of the stage if any,
  // else `prior` (the store's earlier attempts of the stage), else of every task finished in this run.
  // Without any expect() call it is the median over every finished task times what is left (ProgressCounts).
  void prior(const std::string& stage, double median_wall_s) { stages_[stage].prior = median_wall_s; }
  void expect(const std::string& stage) { ++stages_[stage].left; }
  void settled(const std::string& stage);
  void task_wall(const std::string& stage, double s);
  void finish(const ProgressCounts& c);  // final redraw, then a newline on a terminal
  // "ETA 1m20s", or "" if unknown (nothing finished in this run and no prior) or nothing is left.
  std::string eta(const ProgressCounts& c);
  static std::string line(const ProgressCounts& c, const std::string& eta);

 private:
  ProgressMode mode_;
  std::size_t jobs_;
  double interval_;
  struct Stage {
    std::size_t left = 0;
    double prior = -1;  // < 0: none
    std::vector<double> walls;
  };
  std::vector<double> walls_;  // every finished task of this run
  std::map<std::string, Stage> stages_;
  std::chrono::steady_clock::time_point last_;
  bool drawn_ = false;
};

std::string format_duration(double s);  // "850 ms", "12.3 s", "4m05s", "2h03m"

}  // namespace dpiflow::run
