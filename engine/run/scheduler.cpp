#include "engine/run/scheduler.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <sstream>
#include <thread>
#include <unordered_set>

#include <spdlog/spdlog.h>

#include "engine/core/version.hpp"
#include "engine/run/documents.hpp"
#include "engine/run/execution.hpp"
#include "engine/run/run_util.hpp"

namespace dpiflow::run {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::string hostname() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

}  // namespace

std::size_t reconcile_spool(RunStore& store, const std::vector<store::LostAttempt>& lost,
                            const std::string& host, const std::vector<store::LostAttempt>& alive) {
  const std::string spool = store.spool_dir();
  std::error_code ec;
  fs::create_directories(spool, ec);
  std::vector<std::string> keys;
  for (const auto& l : lost) keys.push_back(l.key);
  auto done = keys.empty() ? std::unordered_set<std::string>{} : store.done_keys(keys);
  std::vector<store::FinishedTask> batch;
  for (const auto& l : lost) {
    if (done.count(l.key)) continue;
    SpoolPaths p = spool_paths(spool, l.key, l.attempt);
    std::string why;
    auto r = read_result_file(p.result, l.key, l.attempt, &why);
    if (!r || !r->ok) continue;
    store::FinishedTask t;
    t.key = l.key;
    t.attempt = l.attempt;
    t.output = std::move(r->output);
    t.info.executor = l.executor.empty() ? "local" : l.executor;
    t.info.job_id = l.job_id;
    t.info.host = host;
    t.info.status = store::AttemptStatus::Ok;
    struct stat sb {};
    const double end = ::stat(p.result.c_str(), &sb) == 0 ? double(sb.st_mtime) : now_unix();
    t.info.end_unix = end;
    t.info.start_unix = end - r->wall_s;
    t.info.wall_s = r->wall_s;
    t.info.cpu_s = r->cpu_s;
    t.info.peak_rss_mb = r->peak_rss_mb;
    t.info.dpiflow_version = version();
    t.info.warnings = t.output.warnings;
    t.info.error = "recovered from the spool after the coordinator was lost";
    t.artefact_src = dir_has_files(p.artefact_dir) ? p.artefact_dir : "";
    done.insert(l.key);
    batch.push_back(std::move(t));
  }
  const std::size_t n = batch.size();
  if (!batch.empty()) store.ingest(batch);
  // We hold the coordinator lock: no other coordinator uses the spool now. Clear what earlier runs left,
  // except the files of jobs still queued in a cluster (this run adopts them or leaves them be).
  std::vector<std::string> keep;
  for (const auto& a : alive) keep.push_back(a.key + "." + std::to_string(a.attempt) + ".");
  for (const auto& entry : fs::directory_iterator(spool, ec)) {
    const std::string name = entry.path().filename().string();
    bool kept = !alive.empty() && name == "slurm";
    for (const auto& k : keep) kept = kept || name.rfind(k, 0) == 0;
    if (!kept) fs::remove_all(entry.path(), ec);
  }
  return n;
}

int RunSummary::exit_code() const {
  if (interrupted) return 130;
  if (total.failed || total.skipped || total.not_run) return 1;
  return 0;
}

std::string RunSummary::format() const {
  std::ostringstream o;
  std::size_t w = 5;
  for (const auto& n : names) w = std::max(w, n.name.size());
  auto row = [&](const NameSummary& n) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "  %-*s %7zu %7zu %7zu %7zu %7zu", int(w), n.name.c_str(), n.total,
                  n.cached, n.done, n.failed, n.skipped);
    o << buf;
    if (n.not_run) o << "  (" << n.not_run << " not run)";
    if (n.failed_attempts) o << "  (" << n.failed_attempts << " failed attempts)";
    o << "\n";
  };
  char head[256];
  std::snprintf(head, sizeof head, "  %-*s %7s %7s %7s %7s %7s\n", int(w), "task", "total", "cached", "done",
                "failed", "skipped");
  o << head;
  for (const auto& n : names) row(n);
  row(total);
  if (reconciled) o << "  " << reconciled << " result(s) of lost attempts recovered from the spool\n";
  if (adopted) o << "  " << adopted << " attempt(s) of an earlier run adopted (still queued or running)\n";
  for (const auto& n : notes) o << "  " << n << "\n";
  for (std::size_t i = 0; i < failures.size() && i < 10; ++i)
    o << "  failed: " << failures[i].name << " " << failures[i].key.substr(0, 12) << ": "
      << first_line(failures[i].error) << "\n";
  if (failures.size() > 10) o << "  ... and " << failures.size() - 10 << " more failures (dpiflow status)\n";
  char tail[128];
  std::snprintf(tail, sizeof tail, "%s in %.2f s", interrupted ? "interrupted" : "finished", wall_s);
  o << "  " << tail;
  return o.str();
}

Scheduler::Scheduler(const Workflow& wf, const StageRegistry& registry, RunStore& store,
                     std::map<std::string, Executor*> executors, SchedulerOptions opt)
    : wf_(wf), registry_(registry), store_(store), executors_(std::move(executors)), opt_(std::move(opt)) {
  if (opt_.jobs == 0) opt_.jobs = std::max(1u, std::thread::hardware_concurrency());
  if (opt_.host.empty()) opt_.host = hostname();
}

// Attempts recorded as running whose executor still has them queued (Slurm jobs of an earlier coordinator).
std::vector<store::LostAttempt> Scheduler::alive_attempts() {
  std::vector<store::LostAttempt> out;
  const auto running = store_.running_attempts();
  for (const auto& [name, exec] : executors_) {
    std::vector<std::string> ids;
    for (const auto& r : running)
      if (r.executor == name && !r.job_id.empty()) ids.push_back(r.job_id);
    if (ids.empty()) continue;
    const auto live = exec->alive(ids);
    const std::set<std::string> ls(live.begin(), live.end());
    for (const auto& r : running)
      if (r.executor == name && ls.count(r.job_id)) out.push_back(r);
  }
  return out;
}

RunSummary Scheduler::run() {
  const auto t_start = Clock::now();
  RunSummary summary;
  // What an earlier coordinator left behind: attempts still queued in a cluster stay running (this run adopts
  // those of its workflow); the others are lost, and a result one of them wrote is ingested.
  const auto alive = alive_attempts();
  std::vector<std::int64_t> keep;
  for (const auto& a : alive) keep.push_back(a.attempt);
  auto lost = store_.close_lost_attempts(keep);
  summary.lost = lost.size();
  summary.reconciled = reconcile_spool(store_, lost, opt_.host, alive);
  if (summary.lost)
    spdlog::info(
        "{} attempt(s) of an earlier coordinator closed as lost; {} result(s) recovered from the spool",
        summary.lost, summary.reconciled);
  Execution(wf_, registry_, store_, executors_, opt_, summary, alive).run();
  for (const auto& [name, e] : executors_)
    if (auto s = e->summary(); !s.empty()) summary.notes.push_back(s);
  for (const auto& nm : summary.names) {
    summary.total.total += nm.total;
    summary.total.cached += nm.cached;
    summary.total.done += nm.done;
    summary.total.failed += nm.failed;
    summary.total.skipped += nm.skipped;
    summary.total.not_run += nm.not_run;
    summary.total.failed_attempts += nm.failed_attempts;
  }
  summary.total.name = "all";
  summary.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  return summary;
}

}  // namespace dpiflow::run
