#include "engine/run/execution.hpp"

#include <algorithm>
#include <filesystem>

#include <spdlog/spdlog.h>

#include "engine/core/version.hpp"
#include "engine/run/documents.hpp"
#include "engine/run/partial_inputs.hpp"
#include "engine/run/run_util.hpp"
#include "engine/run/signals.hpp"

namespace dpiflow::run {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

void remove_attempt_files(const std::string& spool, const std::string& key, std::int64_t attempt) {
  SpoolPaths p = spool_paths(spool, key, attempt);
  std::error_code ec;
  fs::remove(p.input, ec);
  fs::remove(p.result, ec);
  fs::remove(p.result + ".tmp", ec);
  fs::remove(p.stderr_file, ec);
  fs::remove_all(p.dir, ec);
}

}  // namespace

Execution::Execution(const Workflow& wf, const StageRegistry& registry, RunStore& store,
                     const std::map<std::string, Executor*>& executors, const SchedulerOptions& opt,
                     RunSummary& summary, const std::vector<store::LostAttempt>& alive)
    : wf_(wf),
      registry_(registry),
      store_(store),
      opt_(opt),
      summary_(summary),
      n_(wf.tasks.size()),
      spool_(store.spool_dir()),
      graph_(wf, opt.rerun),
      state_(n_),
      specs_(n_, nullptr),
      task_name_(n_),
      provisional_(n_),
      given_(n_),
      progress_(opt.progress, opt.jobs) {
  for (const auto& [name, e] : executors) {
    exec_names_.push_back(name);
    execs_.push_back(e);
  }
  ready_.resize(execs_.size());
  adopted_.resize(execs_.size());
  for (const auto& a : alive) alive_.emplace(a.key, a);
  for (std::size_t i = 0; i < n_; ++i) {
    const auto& t = wf_.tasks[i];
    specs_[i] = registry_.find(t.stage);
    auto e = std::find(exec_names_.begin(), exec_names_.end(), t.policy.executor);
    state_[i].exec = e == exec_names_.end() ? kNoExec : std::uint8_t(e - exec_names_.begin());
  }
  name_tasks();
}

// Names in workflow order (then prerequisites' stage names).
void Execution::name_tasks() {
  std::unordered_map<std::string, std::size_t> name_idx;
  for (const auto& nm : wf_.task_names) {
    name_idx.emplace(nm, summary_.names.size());
    summary_.names.push_back(NameSummary{nm});
  }
  for (std::size_t i = 0; i < n_; ++i) {
    const auto& nm = wf_.tasks[i].name;
    auto it = name_idx.find(nm);
    if (it == name_idx.end()) {
      it = name_idx.emplace(nm, summary_.names.size()).first;
      summary_.names.push_back(NameSummary{nm});
    }
    task_name_[i] = std::uint32_t(it->second);
  }
}

// Cached results count as such; a partial result waits for its inputs (docs/canonical-form.md); every other
// task waits for its upstream or is ready.
void Execution::classify() {
  std::vector<std::string> keys;
  keys.reserve(n_);
  for (const auto& t : wf_.tasks) keys.push_back(t.key);
  const auto done = store_.done_keys(keys);
  const auto partial = store_.partial_results(keys);
  std::set<std::string> to_run_stages;
  for (std::uint32_t i = 0; i < n_; ++i) {
    const auto& t = wf_.tasks[i];
    auto& nm = summary_.names[task_name_[i]];
    ++nm.total;
    if (done.count(t.key) && !graph_.forced[i]) {
      auto p = partial.find(t.key);
      if (p == partial.end()) {
        state_[i].st = St::Cached;
        ++n_cached_;
        ++nm.cached;
        continue;
      }
      provisional_[i] = p->second;
    }
    progress_.expect(t.stage);
    to_run_stages.insert(t.stage);
    if (adopt(i)) continue;
    std::int32_t waiting = 0;
    for (std::size_t u = 0; u < t.upstream.size(); ++u) {
      const auto j = graph_.up[i][u];
      if (j != RunGraph::kOutside) {
        if (state_[j].st != St::Cached) ++waiting;
      } else if (!store_.done_keys({t.upstream[u]}).count(t.upstream[u])) {
        ++state_[i].failed_up;  // not in this workflow and not in the store
      }
    }
    state_[i].waiting = waiting;
    if (state_[i].failed_up > tolerance(i)) {
      state_[i].st = St::Skipped;
      ++n_skipped_;
      progress_.settled(t.stage);
      ++nm.skipped;
      failed_now_.push_back(i);
    } else if (waiting == 0) {
      make_ready(i);
    }
  }
  for (std::size_t e = 0; e < execs_.size(); ++e) {  // also when empty: the executor clears what is stale
    summary_.adopted += adopted_[e].size();
    execs_[e]->adopt(adopted_[e]);
  }
  for (const auto& st : to_run_stages)  // the ETA's estimate for a stage until this run finishes one of it
    if (auto m = store_.median_wall_s(st)) progress_.prior(st, *m);
  propagate();
  release_reused();
}

// A task whose attempt of an earlier run a cluster still has queued or running: it runs (for the executor
// that submitted it), with the inputs that attempt was given; nothing is submitted again.
bool Execution::adopt(std::uint32_t i) {
  const auto& t = wf_.tasks[i];
  auto a = alive_.find(t.key);
  if (a == alive_.end() || graph_.forced[i] || !provisional_[i].empty()) return false;
  auto e = std::find(exec_names_.begin(), exec_names_.end(), a->second.executor);
  if (e == exec_names_.end()) return false;
  const auto x = std::size_t(e - exec_names_.begin());
  auto& s = state_[i];
  s.st = St::Running;
  s.exec = std::uint8_t(x);
  s.attempt = a->second.attempt;
  s.attempts = 1;
  s.start_unix = a->second.start_unix;
  given_[i] = a->second.inputs;
  running_idx_.emplace(t.key, i);
  ++n_running_;
  adopted_[x].push_back(Adopted{t.key, a->second.attempt, a->second.job_id});
  return true;
}

std::int32_t Execution::tolerance(std::uint32_t i) const {
  const auto& t = wf_.tasks[i];
  if (t.min_inputs < 0) return 0;
  return std::max<std::int32_t>(0, std::int32_t(t.upstream.size()) - t.min_inputs);
}

// The inputs record task i would have if it started now (partial_inputs: "" = complete), from the
// results' identities only; build_job records the same from the results it loads.
std::string Execution::inputs_now(std::uint32_t i) {
  const auto& t = wf_.tasks[i];
  std::vector<std::string> usable;
  for (std::size_t u = 0; u < t.upstream.size(); ++u) {
    const auto j = graph_.up[i][u];
    if (j == RunGraph::kOutside || (state_[j].st != St::Failed && state_[j].st != St::Skipped))
      usable.push_back(t.upstream[u]);
  }
  return partial_inputs(t.upstream, store_.result_identities(usable));
}

void Execution::make_ready(std::uint32_t i) {
  if (!provisional_[i].empty()) {  // a partial result: reused if its inputs are the same
    const bool same = inputs_now(i) == provisional_[i];
    provisional_[i].clear();
    if (same) {
      state_[i].st = St::Cached;
      ++n_cached_;
      progress_.settled(wf_.tasks[i].stage);
      ++summary_.names[task_name_[i]].cached;
      reused_now_.push_back(i);
      return;
    }
  }
  if (state_[i].exec == kNoExec) {
    state_[i].st = St::Failed;
    ++n_failed_;
    progress_.settled(wf_.tasks[i].stage);
    ++summary_.names[task_name_[i]].failed;
    summary_.failures.push_back(
        {wf_.tasks[i].name, wf_.tasks[i].key,
         "executor '" + wf_.tasks[i].policy.executor + "' is not available in this run"});
    failed_now_.push_back(i);
    return;
  }
  state_[i].st = St::Ready;
  ready_[state_[i].exec].emplace(graph_.rank[i], i);
}

void Execution::release(std::uint32_t u) {
  for (auto k = graph_.down_off[u]; k < graph_.down_off[u + 1]; ++k) {
    const auto d = graph_.down[k];
    if (state_[d].st == St::Waiting && --state_[d].waiting == 0) make_ready(d);
  }
}

void Execution::release_reused() {  // iterative: a chain of reused results must not recurse
  while (!reused_now_.empty()) {
    const auto u = reused_now_.back();
    reused_now_.pop_back();
    release(u);
  }
}

// Fail/skip propagation, iterative (chains of 100,000 tasks must not recurse).
void Execution::propagate() {
  while (!failed_now_.empty()) {
    const auto u = failed_now_.back();
    failed_now_.pop_back();
    for (auto k = graph_.down_off[u]; k < graph_.down_off[u + 1]; ++k) {
      const auto d = graph_.down[k];
      if (state_[d].st != St::Waiting) continue;
      ++state_[d].failed_up;
      const bool prereq_failed =
          specs_[d] && specs_[d]->prerequisite && !graph_.up[d].empty() && graph_.up[d][0] == u;
      if (prereq_failed || state_[d].failed_up > tolerance(d)) {
        state_[d].st = St::Skipped;
        ++n_skipped_;
        progress_.settled(wf_.tasks[d].stage);
        ++summary_.names[task_name_[d]].skipped;
        failed_now_.push_back(d);
      } else if (--state_[d].waiting == 0) {
        make_ready(d);
      }
    }
  }
}

void Execution::fail_for_good(std::uint32_t i, const std::string& error) {
  state_[i].st = St::Failed;
  ++n_failed_;
  progress_.settled(wf_.tasks[i].stage);
  ++summary_.names[task_name_[i]].failed;
  summary_.failures.push_back({wf_.tasks[i].name, wf_.tasks[i].key, error});
  spdlog::warn("task {} {} failed: {}", wf_.tasks[i].name, wf_.tasks[i].key.substr(0, 12), first_line(error));
  failed_now_.push_back(i);
  propagate();
}

store::AttemptInfo Execution::base_info(std::uint32_t i, store::AttemptStatus st) const {
  store::AttemptInfo info;
  info.executor = state_[i].exec == kNoExec ? wf_.tasks[i].policy.executor : exec_names_[state_[i].exec];
  info.host = opt_.host;
  info.start_unix = state_[i].start_unix;
  info.end_unix = now_unix();
  info.status = st;
  info.dpiflow_version = version();
  info.stage_version = wf_.tasks[i].version;
  return info;
}

Job Execution::build_job(std::uint32_t i) {
  const auto& t = wf_.tasks[i];
  Job job;
  job.key = t.key;
  job.spec = specs_[i];
  job.name = t.name;
  job.labels = t.labels;
  job.timeout_s = t.policy.timeout_s;
  job.input.stage = t.stage;
  job.input.key = t.key;
  job.input.params = t.params.json();
  std::unordered_map<std::string, store::ResultIdentity> given;  // the upstream results the job is given
  for (std::size_t u = 0; u < t.upstream.size(); ++u) {
    const auto j = graph_.up[i][u];
    if (j != RunGraph::kOutside && (state_[j].st == St::Failed || state_[j].st == St::Skipped)) continue;
    auto stored = store_.load(t.upstream[u]);
    if (!stored) continue;  // tolerated missing input of a fan-in
    given.emplace(t.upstream[u], store::ResultIdentity{stored->attempt, stored->inputs});
    UpstreamInput in;
    in.name = u < t.upstream_names.size() ? t.upstream_names[u] : stored->stage;
    in.stage = stored->stage;
    in.key = stored->key;
    in.params = std::move(stored->params);
    in.labels = j != RunGraph::kOutside ? wf_.tasks[j].labels : Json::object();
    in.result = std::move(stored->result);
    in.tables = std::move(stored->tables);
    in.artefact_dir = stored->artefact_dir;
    job.input.upstream.push_back(std::move(in));
  }
  given_[i] = partial_inputs(t.upstream, given);
  return job;
}

// Ready tasks to their executors; their attempts begin in one store transaction per executor batch.
void Execution::submit_ready() {
  for (std::size_t e = 0; e < execs_.size(); ++e) {
    const bool is_pool = exec_names_[e] != "inline";
    const bool is_local = exec_names_[e] == "local";  // -j bounds the local pool, not a cluster
    std::vector<Job> jobs;
    std::vector<std::uint32_t> idx;
    std::vector<std::pair<std::string, store::AttemptInfo>> starts;
    while (!ready_[e].empty() && execs_[e]->free_slots() > jobs.size()) {
      if (is_local && n_local_ + jobs.size() >= opt_.jobs) break;
      const auto i = ready_[e].top().second;
      ready_[e].pop();
      if (!specs_[i]) {
        fail_for_good(i, "unknown stage '" + wf_.tasks[i].stage + "'");
        continue;
      }
      state_[i].start_unix = now_unix();
      store::AttemptInfo info = base_info(i, store::AttemptStatus::Running);
      info.end_unix = 0;
      jobs.push_back(build_job(i));
      jobs.back().slurm = wf_.tasks[i].policy.slurm;
      info.inputs = given_[i];
      starts.emplace_back(wf_.tasks[i].key, std::move(info));
      idx.push_back(i);
    }
    if (jobs.empty()) continue;
    const auto ids = store_.begin_attempts(starts);
    for (std::size_t b = 0; b < jobs.size(); ++b) {
      const auto i = idx[b];
      Job& job = jobs[b];
      state_[i].attempt = job.attempt = ids[b];
      ++state_[i].attempts;
      if (is_pool) {
        SpoolPaths p = spool_paths(spool_, job.key, job.attempt);
        make_attempt_dirs(p);
        job.input.work_dir = p.work_dir;
        job.input.artefact_dir = p.artefact_dir;
      }
      state_[i].st = St::Running;
      running_idx_.emplace(job.key, i);
    }
    n_running_ += jobs.size();
    if (is_local) n_local_ += jobs.size();
    execs_[e]->submit(std::move(jobs));
    record_job_ids(e);
  }
}

void Execution::record_job_ids(std::size_t e) {
  auto ids = execs_[e]->take_job_ids();
  if (!ids.empty()) store_.set_job_ids(ids);
}

// A finished task joins the batch that the next flush ingests.
void Execution::handle_finished(std::uint32_t i, Event& ev) {
  const auto& t = wf_.tasks[i];
  store::FinishedTask ft;
  ft.key = t.key;
  ft.attempt = ev.attempt;
  ft.info = base_info(i, store::AttemptStatus::Ok);
  ft.info.job_id = ev.job_id;
  ft.info.wall_s = ev.wall_s;
  ft.info.cpu_s = ev.cpu_s;
  ft.info.peak_rss_mb = ev.peak_rss_mb;
  ft.info.warnings = ev.warnings;
  ft.info.inputs = given_[i];
  if (!given_[i].empty()) {
    const std::string w = "partial result: " + describe_partial(given_[i]) +
                          "; the next run recomputes it once its inputs are complete";
    ft.info.warnings.push_back(w);
    spdlog::warn("task {} {}: {}", t.name, t.key.substr(0, 12), w);
  }
  ft.output = std::move(*ev.output);
  ft.artefact_src = dir_has_files(ev.artefact_dir) ? ev.artefact_dir : "";
  progress_.task_wall(t.stage, ev.wall_s);
  if (batch_.empty()) batch_first_ = Clock::now();
  state_[i].st = St::Ingesting;
  batch_.push_back(std::move(ft));
  batch_idx_.push_back(i);
}

void Execution::handle(Event& ev) {
  auto it = running_idx_.find(ev.key);
  if (it == running_idx_.end()) return;
  const auto i = it->second;
  running_idx_.erase(it);
  --n_running_;
  if (exec_names_[state_[i].exec] == "local") --n_local_;
  const auto& t = wf_.tasks[i];
  if (ev.kind == EventKind::Finished && ev.output) return handle_finished(i, ev);
  store::AttemptStatus st = ev.kind == EventKind::Timeout     ? store::AttemptStatus::Timeout
                            : ev.kind == EventKind::Cancelled ? store::AttemptStatus::Cancelled
                                                              : store::AttemptStatus::Failed;
  auto info = base_info(i, st);
  info.job_id = ev.job_id;
  info.wall_s = ev.wall_s;
  info.cpu_s = ev.cpu_s;
  info.peak_rss_mb = ev.peak_rss_mb;
  info.error = ev.error;
  store_.end_attempt(ev.attempt, info);
  if (pool(i)) remove_attempt_files(spool_, t.key, ev.attempt);
  if (ev.kind == EventKind::Cancelled) {
    state_[i].st = St::Ready;  // not run; counted as such at the end
    return;
  }
  ++summary_.names[task_name_[i]].failed_attempts;
  const bool retry = ev.retryable && state_[i].attempts <= t.policy.retries && !stop_requested();
  if (retry) {
    spdlog::info("task {} {} attempt {} failed ({}), retrying", t.name, t.key.substr(0, 12),
                 state_[i].attempts, first_line(ev.error));
    make_ready(i);
    return;
  }
  fail_for_good(i, ev.error);
}

// The batch into the store in one transaction; if the store refuses it, one transaction per task finds the
// culprits and ingests the others.
void Execution::flush() {
  if (batch_.empty()) return;
  std::vector<char> ok(batch_.size(), 1);
  std::vector<std::string> errors(batch_.size());
  const auto t0 = Clock::now();
  try {
    store_.ingest(batch_);
    spdlog::debug("ingested {} tasks in {:.3f} s", batch_.size(),
                  std::chrono::duration<double>(Clock::now() - t0).count());
  } catch (const std::exception&) {
    for (std::size_t b = 0; b < batch_.size(); ++b) {
      std::vector<store::FinishedTask> one;
      one.push_back(std::move(batch_[b]));
      try {
        store_.ingest(one);
      } catch (const std::exception& e1) {
        ok[b] = 0;
        errors[b] = std::string("the store refused the result: ") + e1.what();
      }
    }
  }
  for (std::size_t b = 0; b < batch_idx_.size(); ++b) {
    const auto i = batch_idx_[b];
    if (ok[b]) {
      state_[i].st = St::Done;
      ++n_done_;
      progress_.settled(wf_.tasks[i].stage);
      ++summary_.names[task_name_[i]].done;
      release(i);
    } else {
      auto info = base_info(i, store::AttemptStatus::Failed);
      info.error = errors[b];
      store_.end_attempt(state_[i].attempt, info);
      ++summary_.names[task_name_[i]].failed_attempts;
      fail_for_good(i, errors[b]);
    }
    if (pool(i)) remove_attempt_files(spool_, wf_.tasks[i].key, state_[i].attempt);
  }
  batch_.clear();
  batch_idx_.clear();
}

ProgressCounts Execution::counts() const {
  ProgressCounts c;
  c.total = n_;
  c.done = n_done_;
  c.cached = n_cached_;
  c.running = n_running_;
  c.failed = n_failed_;
  c.skipped = n_skipped_;
  return c;
}

void Execution::loop() {
  const auto any_ready = [&] {
    for (auto& r : ready_)
      if (!r.empty()) return true;
    return false;
  };
  for (;;) {
    if (stop_requested()) break;
    propagate();  // failures found while releasing (a task whose executor is missing)
    release_reused();
    submit_ready();
    if (n_running_ == 0 && !any_ready()) {
      flush();
      if (!any_ready() && reused_now_.empty() && failed_now_.empty()) break;
      continue;
    }
    // Wait for events: never longer than until the batch must be flushed.
    double wait = 0.05;
    if (!batch_.empty())
      wait = std::max(
          0.0, opt_.ingest_interval_s - std::chrono::duration<double>(Clock::now() - batch_first_).count());
    bool inline_busy = false;
    for (std::size_t e = 0; e < execs_.size(); ++e)
      if (exec_names_[e] == "inline" && execs_[e]->running()) inline_busy = true;
    for (std::size_t e = 0; e < execs_.size(); ++e) {
      if (!execs_[e]->running()) continue;
      for (auto& ev : execs_[e]->poll(inline_busy ? 0.0 : wait)) {
        handle(ev);
        if (batch_.size() >= opt_.ingest_batch) flush();
      }
      record_job_ids(e);
    }
    const bool due = !batch_.empty() && (batch_.size() >= opt_.ingest_batch || n_running_ == 0 ||
                                         std::chrono::duration<double>(Clock::now() - batch_first_).count() >=
                                             opt_.ingest_interval_s);
    if (due) flush();
    progress_.update(counts());
  }
}

void Execution::interrupt() {
  summary_.interrupted = true;
  for (auto* e : execs_)
    for (auto& ev : e->cancel_all()) handle(ev);
  flush();
  spdlog::warn(
      "interrupted by signal {}: running tasks cancelled, finished results kept; run again to resume",
      stop_signal());
}

void Execution::count_not_run() {
  for (std::size_t i = 0; i < n_; ++i)
    if (state_[i].st == St::Waiting || state_[i].st == St::Ready || state_[i].st == St::Running)
      ++summary_.names[task_name_[i]].not_run;
}

void Execution::run() {
  classify();
  loop();
  if (stop_requested()) interrupt();
  progress_.finish(counts());
  count_not_run();
}

}  // namespace dpiflow::run
