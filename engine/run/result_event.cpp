#include "engine/run/result_event.hpp"

namespace dpiflow::run {

Event result_event(const std::string& key, std::int64_t attempt, const SpoolPaths& paths,
                   std::string job_id) {
  Event e;
  e.key = key;
  e.attempt = attempt;
  e.job_id = std::move(job_id);
  e.result_path = paths.result;
  e.artefact_dir = paths.artefact_dir;
  std::string why;
  auto r = read_result_file(paths.result, key, attempt, &why);
  if (!r) {
    e.kind = EventKind::Failed;
    e.error = why;
    return e;
  }
  if (!r->ok) {
    e.kind = EventKind::Failed;
    e.error = r->error;
    e.retryable = r->retryable;
    const std::string tail = file_tail(paths.stderr_file);
    if (!tail.empty()) e.error += "\n--- stderr tail ---\n" + tail;
  } else {
    e.kind = EventKind::Finished;
    e.output = std::move(r->output);
    e.warnings = e.output->warnings;
  }
  e.wall_s = r->wall_s;
  e.cpu_s = r->cpu_s;
  e.peak_rss_mb = r->peak_rss_mb;
  return e;
}

}  // namespace dpiflow::run
