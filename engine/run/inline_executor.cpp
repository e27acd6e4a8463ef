#include "engine/run/inline_executor.hpp"

#include <unistd.h>

#include "engine/run/signals.hpp"
#include "engine/run/worker.hpp"

namespace dpiflow::run {

void InlineExecutor::submit(std::vector<Job> batch) {
  for (auto& j : batch) queue_.push_back(std::move(j));
}

std::vector<Event> InlineExecutor::poll(double /*wait_s*/) {
  std::vector<Event> events;
  events.reserve(queue_.size());
  static const std::string pid = std::to_string(::getpid());
  while (!queue_.empty() && !stop_requested()) {  // the rest stays queued (cancel_all) when the run stops
    Job job = std::move(queue_.front());
    queue_.pop_front();
    ResultFile r = run_stage_attempt(*job.spec, job.input, job.attempt, false);
    Event e;
    e.key = job.key;
    e.attempt = job.attempt;
    e.job_id = pid;
    e.wall_s = r.wall_s;
    e.cpu_s = r.cpu_s;
    e.peak_rss_mb = r.peak_rss_mb;
    e.artefact_dir = job.input.artefact_dir;
    if (r.ok) {
      e.kind = EventKind::Finished;
      e.warnings = r.output.warnings;
      e.output = std::move(r.output);
    } else {
      e.kind = EventKind::Failed;
      e.error = r.error;
      e.retryable = r.retryable;
    }
    events.push_back(std::move(e));
  }
  return events;
}

std::vector<Event> InlineExecutor::cancel_all() {
  std::vector<Event> events;
  for (auto& j : queue_) {
    Event e;
    e.key = j.key;
    e.attempt = j.attempt;
    e.kind = EventKind::Cancelled;
    e.error = "cancelled: the run was interrupted";
    events.push_back(std::move(e));
  }
  queue_.clear();
  return events;
}

}  // namespace dpiflow::run
