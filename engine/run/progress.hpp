// The run's progress: a live line on a terminal (done/total, cached, running, failed, ETA), a log line every
// few seconds otherwise, nothing with --quiet.
#pragma once
#include <chrono>
#include <cstddef>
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
  void task_wall(double s) { walls_.push_back(s); }
  void finish(const ProgressCounts& c);  // final redraw, then a newline on a terminal
  // "ETA 1m20s" from the median wall time of finished tasks; "" if unknown.
  std::string eta(const ProgressCounts& c);
  static std::string line(const ProgressCounts& c, const std::string& eta);

 private:
  ProgressMode mode_;
  std::size_t jobs_;
  double interval_;
  std::vector<double> walls_;
  std::chrono::steady_clock::time_point last_;
  bool drawn_ = false;
};

std::string format_duration(double s);  // "850 ms", "12.3 s", "4m05s", "2h03m"

}  // namespace dpiflow::run
