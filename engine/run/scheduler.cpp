#include "engine/run/scheduler.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <queue>
#include <set>
#include <sstream>
#include <thread>
#include <unordered_map>

#include <spdlog/spdlog.h>

#include "engine/core/version.hpp"
#include "engine/run/documents.hpp"
#include "engine/run/partial_inputs.hpp"
#include "engine/run/signals.hpp"

namespace dpiflow::run {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double now_unix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string hostname() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

enum class St : std::uint8_t { Waiting, Ready, Running, Ingesting, Done, Cached, Failed, Skipped };

struct TaskState {
  St st = St::Waiting;
  std::uint8_t exec = 0;       // index into the executor list
  std::uint16_t attempts = 0;  // attempts started in this run
  std::int32_t waiting = 0;    // upstream tasks not yet available
  std::int32_t failed_up = 0;  // upstream tasks failed or skipped
  std::int64_t attempt = 0;    // current attempt id
  double start_unix = 0;
};

void remove_attempt_files(const std::string& spool, const std::string& key, std::int64_t attempt) {
  SpoolPaths p = spool_paths(spool, key, attempt);
  std::error_code ec;
  fs::remove(p.input, ec);
  fs::remove(p.result, ec);
  fs::remove(p.result + ".tmp", ec);
  fs::remove(p.stderr_file, ec);
  fs::remove_all(p.dir, ec);
}

bool dir_has_files(const std::string& dir) {
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return false;
  return !fs::is_empty(dir, ec);
}

std::string first_line(const std::string& s) {
  auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

}  // namespace

std::size_t reconcile_spool(RunStore& store, const std::vector<store::LostAttempt>& lost,
                            const std::string& host) {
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
    t.info.executor = "local";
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
  // We hold the coordinator lock: nothing else uses the spool now. Clear what earlier runs left.
  for (const auto& entry : fs::directory_iterator(spool, ec)) fs::remove_all(entry.path(), ec);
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

RunSummary Scheduler::run() {
  const auto t_start = Clock::now();
  RunSummary summary;
  const std::string spool = store_.spool_dir();
  const std::size_t n = wf_.tasks.size();

  // ---- 1. what a dead coordinator left behind -------------------------------------------------------------
  auto lost = store_.close_lost_attempts();
  summary.lost = lost.size();
  summary.reconciled = reconcile_spool(store_, lost, opt_.host);
  if (summary.lost)
    spdlog::info(
        "{} attempt(s) of an earlier coordinator closed as lost; {} result(s) recovered from the spool",
        summary.lost, summary.reconciled);

  // ---- 2. the cache ---------------------------------------------------------------------------------------
  std::vector<std::string> keys;
  keys.reserve(n);
  for (const auto& t : wf_.tasks) keys.push_back(t.key);
  const auto done = store_.done_keys(keys);
  // Partial results (docs/canonical-form.md): reused only if the task's inputs are the same when it is ready.
  const auto partial = store_.partial_results(keys);
  std::vector<std::string> provisional(n);  // a stored partial result's inputs, until the task is ready
  std::vector<std::string> given(n);        // the inputs record of the task's running attempt

  // Executors, by index.
  std::vector<std::string> exec_names;
  std::vector<Executor*> execs;
  for (auto& [name, e] : executors_) {
    exec_names.push_back(name);
    execs.push_back(e);
  }
  const std::uint8_t kNoExec = 255;

  // Names, in workflow order (then prerequisites' stage names).
  std::unordered_map<std::string, std::size_t> name_idx;
  for (const auto& nm : wf_.task_names) {
    name_idx.emplace(nm, summary.names.size());
    summary.names.push_back(NameSummary{nm});
  }
  std::vector<std::uint32_t> task_name(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& nm = wf_.tasks[i].name;
    auto it = name_idx.find(nm);
    if (it == name_idx.end()) {
      it = name_idx.emplace(nm, summary.names.size()).first;
      summary.names.push_back(NameSummary{nm});
    }
    task_name[i] = std::uint32_t(it->second);
  }

  // ---- 3. the DAG (downstream edges as one flat array) ----------------------------------------------------
  std::vector<TaskState> state(n);
  std::vector<std::vector<std::uint32_t>> up_idx(n);  // in-workflow upstream positions (-1 if outside)
  std::vector<std::uint32_t> down_off(n + 1, 0), down;
  std::vector<char> forced(n, 0);
  std::vector<const StageSpec*> specs(n, nullptr);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& t = wf_.tasks[i];
    specs[i] = registry_.find(t.stage);
    bool f = opt_.rerun.count(t.stage) || opt_.rerun.count(t.name);
    for (const auto& u : t.upstream) {
      auto it = wf_.index.find(u);
      std::uint32_t j = it == wf_.index.end() ? UINT32_MAX : std::uint32_t(it->second);
      up_idx[i].push_back(j);
      if (j != UINT32_MAX) {
        ++down_off[j + 1];
        if (forced[j]) f = true;
      }
    }
    forced[i] = f;
    auto e = std::find(exec_names.begin(), exec_names.end(), t.policy.executor);
    state[i].exec = e == exec_names.end() ? kNoExec : std::uint8_t(e - exec_names.begin());
  }
  for (std::size_t i = 0; i < n; ++i) down_off[i + 1] += down_off[i];
  down.resize(down_off[n]);
  {
    std::vector<std::uint32_t> fill(down_off.begin(), down_off.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      for (auto j : up_idx[i])
        if (j != UINT32_MAX) down[fill[j]++] = std::uint32_t(i);
  }

  // Ready tasks leave in the order of a depth-first post-order from the sinks (tasks nothing in the workflow
  // depends on, taken in workflow order): each result's whole upstream, then that result, before the next
  // result's. A campaign thus delivers its first end results early instead of running every task of a stage
  // before any of the next (the order of a plain first-in first-out queue).
  std::vector<std::uint32_t> rank(n, UINT32_MAX);
  {
    std::uint32_t next = 0;
    std::vector<std::pair<std::uint32_t, std::size_t>> stack;  // (task, next upstream to visit)
    for (std::size_t s0 = 0; s0 < n; ++s0) {
      if (down_off[s0 + 1] != down_off[s0] || rank[s0] != UINT32_MAX) continue;
      rank[s0] = UINT32_MAX - 1;  // on the stack
      stack.emplace_back(std::uint32_t(s0), 0);
      while (!stack.empty()) {
        auto& [t, k] = stack.back();
        if (k < up_idx[t].size()) {
          const auto u = up_idx[t][k++];
          if (u != UINT32_MAX && rank[u] == UINT32_MAX) {
            rank[u] = UINT32_MAX - 1;
            stack.emplace_back(u, 0);
          }
        } else {
          rank[t] = next++;
          stack.pop_back();
        }
      }
    }
  }
  using Ranked = std::pair<std::uint32_t, std::uint32_t>;  // (rank, task)
  using ReadyQueue = std::priority_queue<Ranked, std::vector<Ranked>, std::greater<>>;
  std::vector<ReadyQueue> ready(execs.size());
  std::size_t n_running = 0, n_done = 0, n_cached = 0, n_failed = 0, n_skipped = 0;
  Progress progress(opt_.progress, opt_.jobs);
  auto settled = [&](std::uint32_t i) { progress.settled(wf_.tasks[i].stage); };
  std::vector<std::uint32_t> failed_now;  // tasks to fail/skip, processed by propagate()

  auto tolerance = [&](std::size_t i) -> std::int32_t {
    const auto& t = wf_.tasks[i];
    if (t.min_inputs < 0) return 0;
    return std::max<std::int32_t>(0, std::int32_t(t.upstream.size()) - t.min_inputs);
  };
  // The inputs record of task i if it started now (partial_inputs: "" = complete).
  auto inputs_now = [&](std::uint32_t i) {
    const auto& t = wf_.tasks[i];
    std::vector<std::string> usable;
    for (std::size_t u = 0; u < t.upstream.size(); ++u) {
      const auto j = up_idx[i][u];
      if (j == UINT32_MAX || (state[j].st != St::Failed && state[j].st != St::Skipped))
        usable.push_back(t.upstream[u]);
    }
    return partial_inputs(t.upstream, store_.result_identities(usable));
  };
  std::vector<std::uint32_t> reused_now;  // partial results found valid: their dependents to release
  auto make_ready = [&](std::uint32_t i) {
    if (!provisional[i].empty()) {
      const bool same = inputs_now(i) == provisional[i];
      provisional[i].clear();
      if (same) {
        state[i].st = St::Cached;
        ++n_cached;
        settled(i);
        ++summary.names[task_name[i]].cached;
        reused_now.push_back(i);
        return;
      }
    }
    if (state[i].exec == kNoExec) {
      state[i].st = St::Failed;
      ++n_failed;
      settled(i);
      ++summary.names[task_name[i]].failed;
      summary.failures.push_back(
          {wf_.tasks[i].name, wf_.tasks[i].key,
           "executor '" + wf_.tasks[i].policy.executor + "' is not available in this run"});
      failed_now.push_back(i);
      return;
    }
    state[i].st = St::Ready;
    ready[state[i].exec].emplace(rank[i], i);
  };
  // Fail/skip propagation, iterative (chains of 100,000 tasks must not recurse).
  auto propagate = [&]() {
    while (!failed_now.empty()) {
      auto u = failed_now.back();
      failed_now.pop_back();
      for (auto k = down_off[u]; k < down_off[u + 1]; ++k) {
        auto d = down[k];
        if (state[d].st != St::Waiting) continue;
        ++state[d].failed_up;
        const bool prereq_failed =
            specs[d] && specs[d]->prerequisite && !up_idx[d].empty() && up_idx[d][0] == u;
        if (prereq_failed || state[d].failed_up > tolerance(d)) {
          state[d].st = St::Skipped;
          ++n_skipped;
          settled(d);
          ++summary.names[task_name[d]].skipped;
          failed_now.push_back(d);
        } else if (--state[d].waiting == 0) {
          make_ready(d);
        }
      }
    }
  };
  auto release = [&](std::uint32_t u) {
    for (auto k = down_off[u]; k < down_off[u + 1]; ++k) {
      auto d = down[k];
      if (state[d].st == St::Waiting && --state[d].waiting == 0) make_ready(d);
    }
  };
  auto release_reused = [&]() {  // iterative: a chain of reused results must not recurse
    while (!reused_now.empty()) {
      const auto u = reused_now.back();
      reused_now.pop_back();
      release(u);
    }
  };

  std::set<std::string> to_run_stages;
  for (std::size_t i = 0; i < n; ++i) {
    auto& nm = summary.names[task_name[i]];
    ++nm.total;
    if (done.count(wf_.tasks[i].key) && !forced[i]) {
      auto p = partial.find(wf_.tasks[i].key);
      if (p == partial.end()) {
        state[i].st = St::Cached;
        ++n_cached;
        ++nm.cached;
        continue;
      }
      provisional[i] = p->second;  // waits for its inputs like a task to run; reused if they are the same
    }
    progress.expect(wf_.tasks[i].stage);
    to_run_stages.insert(wf_.tasks[i].stage);
    std::int32_t waiting = 0;
    bool missing_upstream = false;
    for (auto j : up_idx[i]) {
      if (j == UINT32_MAX)
        missing_upstream = true;  // not in this workflow: must already be in the store
      else if (state[j].st != St::Cached)
        ++waiting;
    }
    if (missing_upstream) {
      for (const auto& u : wf_.tasks[i].upstream)
        if (!wf_.index.count(u) && !store_.done_keys({u}).count(u)) ++state[i].failed_up;
    }
    state[i].waiting = waiting;
    if (state[i].failed_up > tolerance(i)) {
      state[i].st = St::Skipped;
      ++n_skipped;
      settled(std::uint32_t(i));
      ++nm.skipped;
      failed_now.push_back(std::uint32_t(i));
    } else if (waiting == 0) {
      make_ready(std::uint32_t(i));
    }
  }
  for (const auto& st : to_run_stages)  // the ETA's estimate for a stage until this run finishes one of it
    if (auto m = store_.median_wall_s(st)) progress.prior(st, *m);
  propagate();
  release_reused();

  // ---- 4. run ---------------------------------------------------------------------------------------------
  auto counts = [&]() {
    ProgressCounts c;
    c.total = n;
    c.done = n_done;
    c.cached = n_cached;
    c.running = n_running;
    c.failed = n_failed;
    c.skipped = n_skipped;
    return c;
  };

  std::vector<store::FinishedTask> batch;
  std::vector<std::uint32_t> batch_idx;
  Clock::time_point batch_first{};
  std::unordered_map<std::string, std::uint32_t> running_idx;  // key -> task, for events

  auto base_info = [&](std::size_t i, store::AttemptStatus st) {
    store::AttemptInfo info;
    info.executor = state[i].exec == kNoExec ? wf_.tasks[i].policy.executor : exec_names[state[i].exec];
    info.host = opt_.host;
    info.start_unix = state[i].start_unix;
    info.end_unix = now_unix();
    info.status = st;
    info.dpiflow_version = version();
    info.stage_version = wf_.tasks[i].version;
    return info;
  };

  auto fail_for_good = [&](std::uint32_t i, const std::string& error) {
    state[i].st = St::Failed;
    ++n_failed;
    settled(i);
    ++summary.names[task_name[i]].failed;
    summary.failures.push_back({wf_.tasks[i].name, wf_.tasks[i].key, error});
    spdlog::warn("task {} {} failed: {}", wf_.tasks[i].name, wf_.tasks[i].key.substr(0, 12),
                 first_line(error));
    failed_now.push_back(i);
    propagate();
  };

  auto flush = [&]() {
    if (batch.empty()) return;
    std::vector<char> ok(batch.size(), 1);
    std::vector<std::string> errors(batch.size());
    try {
      store_.ingest(batch);
    } catch (const std::exception& e) {
      // Find the culprit(s): one transaction per task.
      for (std::size_t b = 0; b < batch.size(); ++b) {
        std::vector<store::FinishedTask> one;
        one.push_back(std::move(batch[b]));
        try {
          store_.ingest(one);
        } catch (const std::exception& e1) {
          ok[b] = 0;
          errors[b] = std::string("the store refused the result: ") + e1.what();
        }
      }
    }
    for (std::size_t b = 0; b < batch_idx.size(); ++b) {
      auto i = batch_idx[b];
      if (ok[b]) {
        state[i].st = St::Done;
        ++n_done;
        settled(i);
        ++summary.names[task_name[i]].done;
        release(i);
      } else {
        auto info = base_info(i, store::AttemptStatus::Failed);
        info.error = errors[b];
        store_.end_attempt(state[i].attempt, info);
        ++summary.names[task_name[i]].failed_attempts;
        fail_for_good(i, errors[b]);
      }
      if (state[i].exec != kNoExec && exec_names[state[i].exec] != "inline")
        remove_attempt_files(spool, wf_.tasks[i].key, state[i].attempt);
    }
    batch.clear();
    batch_idx.clear();
  };

  auto build_job = [&](std::uint32_t i) {
    const auto& t = wf_.tasks[i];
    Job job;
    job.key = t.key;
    job.spec = specs[i];
    job.name = t.name;
    job.labels = t.labels;
    job.timeout_s = t.policy.timeout_s;
    job.input.stage = t.stage;
    job.input.key = t.key;
    job.input.params = t.params.json();
    for (std::size_t u = 0; u < t.upstream.size(); ++u) {
      auto j = up_idx[i][u];
      if (j != UINT32_MAX && (state[j].st == St::Failed || state[j].st == St::Skipped)) continue;
      auto stored = store_.load(t.upstream[u]);
      if (!stored) continue;  // tolerated missing input of a fan-in
      UpstreamInput in;
      in.name = u < t.upstream_names.size() ? t.upstream_names[u] : stored->stage;
      in.stage = stored->stage;
      in.key = stored->key;
      in.params = std::move(stored->params);
      in.labels = j != UINT32_MAX ? wf_.tasks[j].labels : Json::object();
      in.result = std::move(stored->result);
      in.tables = std::move(stored->tables);
      in.artefact_dir = stored->artefact_dir;
      job.input.upstream.push_back(std::move(in));
    }
    return job;
  };

  // Ready tasks to their executors; their attempts begin in one store transaction per executor batch.
  auto submit_ready = [&]() {
    for (std::size_t e = 0; e < execs.size(); ++e) {
      const bool pool = exec_names[e] != "inline";
      std::vector<Job> jobs;
      std::vector<std::uint32_t> idx;
      std::vector<std::pair<std::string, store::AttemptInfo>> starts;
      while (!ready[e].empty() && execs[e]->free_slots() > jobs.size()) {
        if (pool && n_running + jobs.size() >= opt_.jobs) break;
        const auto i = ready[e].top().second;
        ready[e].pop();
        if (!specs[i]) {
          fail_for_good(i, "unknown stage '" + wf_.tasks[i].stage + "'");
          continue;
        }
        state[i].start_unix = now_unix();
        store::AttemptInfo info = base_info(i, store::AttemptStatus::Running);
        info.end_unix = 0;
        info.inputs = given[i] = inputs_now(i);
        starts.emplace_back(wf_.tasks[i].key, std::move(info));
        jobs.push_back(build_job(i));
        idx.push_back(i);
      }
      if (jobs.empty()) continue;
      const auto ids = store_.begin_attempts(starts);
      for (std::size_t b = 0; b < jobs.size(); ++b) {
        const auto i = idx[b];
        Job& job = jobs[b];
        state[i].attempt = job.attempt = ids[b];
        ++state[i].attempts;
        if (pool) {
          SpoolPaths p = spool_paths(spool, job.key, job.attempt);
          make_attempt_dirs(p);
          job.input.work_dir = p.work_dir;
          job.input.artefact_dir = p.artefact_dir;
        }
        state[i].st = St::Running;
        running_idx.emplace(job.key, i);
      }
      n_running += jobs.size();
      execs[e]->submit(std::move(jobs));
    }
  };

  auto handle = [&](Event& ev) {
    auto it = running_idx.find(ev.key);
    if (it == running_idx.end()) return;
    const auto i = it->second;
    running_idx.erase(it);
    --n_running;
    const auto& t = wf_.tasks[i];
    if (ev.kind == EventKind::Finished && ev.output) {
      store::FinishedTask ft;
      ft.key = t.key;
      ft.attempt = ev.attempt;
      ft.info = base_info(i, store::AttemptStatus::Ok);
      ft.info.job_id = ev.job_id;
      ft.info.wall_s = ev.wall_s;
      ft.info.cpu_s = ev.cpu_s;
      ft.info.peak_rss_mb = ev.peak_rss_mb;
      ft.info.warnings = ev.warnings;
      ft.info.inputs = given[i];
      if (!given[i].empty()) {
        const std::string w = "partial result: " + describe_partial(given[i]) +
                              "; the next run recomputes it once its inputs are complete";
        ft.info.warnings.push_back(w);
        spdlog::warn("task {} {}: {}", t.name, t.key.substr(0, 12), w);
      }
      ft.output = std::move(*ev.output);
      ft.artefact_src = dir_has_files(ev.artefact_dir) ? ev.artefact_dir : "";
      progress.task_wall(t.stage, ev.wall_s);
      if (batch.empty()) batch_first = Clock::now();
      state[i].st = St::Ingesting;
      batch.push_back(std::move(ft));
      batch_idx.push_back(i);
      return;
    }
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
    if (state[i].exec != kNoExec && exec_names[state[i].exec] != "inline")
      remove_attempt_files(spool, t.key, ev.attempt);
    if (ev.kind == EventKind::Cancelled) {
      state[i].st = St::Ready;  // not run; counted as such below
      return;
    }
    ++summary.names[task_name[i]].failed_attempts;
    const bool retry = ev.retryable && state[i].attempts <= t.policy.retries && !stop_requested();
    if (retry) {
      spdlog::info("task {} {} attempt {} failed ({}), retrying", t.name, t.key.substr(0, 12),
                   state[i].attempts, first_line(ev.error));
      make_ready(i);
      return;
    }
    fail_for_good(i, ev.error);
  };

  for (;;) {
    if (stop_requested()) break;
    release_reused();
    submit_ready();
    bool any_ready = false;
    for (auto& r : ready) any_ready |= !r.empty();
    if (n_running == 0 && !any_ready) {
      flush();
      for (auto& r : ready) any_ready |= !r.empty();
      if (!any_ready && reused_now.empty()) break;
      continue;
    }
    // Wait for events: never longer than until the batch must be flushed.
    double wait = 0.05;
    if (!batch.empty())
      wait = std::max(
          0.0, opt_.ingest_interval_s - std::chrono::duration<double>(Clock::now() - batch_first).count());
    bool inline_busy = false;
    for (std::size_t e = 0; e < execs.size(); ++e)
      if (exec_names[e] == "inline" && execs[e]->running()) inline_busy = true;
    for (std::size_t e = 0; e < execs.size(); ++e) {
      if (!execs[e]->running()) continue;
      auto events = execs[e]->poll(inline_busy ? 0.0 : wait);
      for (auto& ev : events) {
        handle(ev);
        if (batch.size() >= opt_.ingest_batch) flush();
      }
    }
    if (batch.size() >= opt_.ingest_batch ||
        (!batch.empty() &&
         std::chrono::duration<double>(Clock::now() - batch_first).count() >= opt_.ingest_interval_s) ||
        (!batch.empty() && n_running == 0))
      flush();
    progress.update(counts());
  }

  if (stop_requested()) {
    summary.interrupted = true;
    for (auto* e : execs)
      for (auto& ev : e->cancel_all()) handle(ev);
    flush();
    spdlog::warn(
        "interrupted by signal {}: running tasks cancelled, finished results kept; run again to resume",
        stop_signal());
  }
  progress.finish(counts());

  for (std::size_t i = 0; i < n; ++i)
    if (state[i].st == St::Waiting || state[i].st == St::Ready || state[i].st == St::Running)
      ++summary.names[task_name[i]].not_run;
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
