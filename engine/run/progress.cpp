#include "engine/run/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <spdlog/spdlog.h>

namespace dpiflow::run {

std::string format_duration(double s) {
  char buf[64];
  if (s < 1)
    std::snprintf(buf, sizeof buf, "%.0f ms", s * 1000);
  else if (s < 60)
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%dm%02ds", int(s / 60), int(std::fmod(s, 60)));
  else
    std::snprintf(buf, sizeof buf, "%dh%02dm", int(s / 3600), int(std::fmod(s, 3600) / 60));
  return buf;
}

Progress::Progress(ProgressMode mode, std::size_t jobs, double log_interval_s)
    : mode_(mode), jobs_(std::max<std::size_t>(1, jobs)), interval_(log_interval_s) {
  if (mode_ == ProgressMode::Auto) mode_ = ::isatty(2) ? ProgressMode::Live : ProgressMode::Log;
  last_ = std::chrono::steady_clock::now();
}

namespace {
double median(std::vector<double>& v) {
  auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}
}  // namespace

void Progress::settled(const std::string& stage) {
  auto& s = stages_[stage];
  if (s.left > 0) --s.left;
}

void Progress::task_wall(const std::string& stage, double s) {
  walls_.push_back(s);
  stages_[stage].walls.push_back(s);
}

std::string Progress::eta(const ProgressCounts& c) {
  bool per_stage = false;
  for (const auto& [name, s] : stages_) per_stage |= s.left > 0;
  if (!per_stage) {
    if (walls_.empty()) return "";
    const std::size_t left = c.total - std::min(c.total, c.done + c.cached + c.failed + c.skipped);
    if (left == 0) return "";
    return "ETA " + format_duration(median(walls_) * double(left) / double(jobs_));
  }
  double all = -1;
  if (!walls_.empty()) all = median(walls_);
  double total_s = 0;
  for (auto& [name, s] : stages_) {
    if (s.left == 0) continue;
    const double each = !s.walls.empty() ? median(s.walls) : s.prior >= 0 ? s.prior : all;
    if (each < 0) return "";  // a stage with work left and nothing to estimate it by
    total_s += each * double(s.left);
  }
  return "ETA " + format_duration(total_s / double(jobs_));
}

std::string Progress::line(const ProgressCounts& c, const std::string& eta) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "[%zu/%zu] cached %zu, running %zu, failed %zu", c.done + c.cached, c.total,
                c.cached, c.running, c.failed);
  std::string s = buf;
  if (c.skipped) s += ", skipped " + std::to_string(c.skipped);
  if (!eta.empty()) s += ", " + eta;
  return s;
}

void Progress::update(const ProgressCounts& c, bool force) {
  if (mode_ == ProgressMode::Quiet) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (mode_ == ProgressMode::Live) {
    if (!force && since < 0.1) return;
    std::fprintf(stderr, "\r\033[K%s", line(c, eta(c)).c_str());
    std::fflush(stderr);
    drawn_ = true;
  } else {
    if (!force && since < interval_) return;
    spdlog::info("{}", line(c, eta(c)));
  }
  last_ = now;
}

void Progress::finish(const ProgressCounts& c) {
  if (mode_ == ProgressMode::Quiet) return;
  if (mode_ == ProgressMode::Live) {
    std::fprintf(stderr, "\r\033[K%s\n", line(c, "").c_str());
    std::fflush(stderr);
  }
}

}  // namespace dpiflow::run
