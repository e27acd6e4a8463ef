// The worker-pool executor against the real `dpiflow worker` binary: crash isolation, timeouts, non-finite
// results, replacement of dead workers.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <thread>

#include "engine/run/local_executor.hpp"
#include "run_test_util.hpp"

namespace dpiflow::testing {
namespace {
using run::Event;
using run::EventKind;

run::Job noop_job(const std::string& spool, const std::string& key, std::int64_t attempt, Json params,
                  double timeout_s = 0) {
  run::Job j;
  j.key = key;
  j.attempt = attempt;
  j.spec = stages().find("noop");
  j.name = "t";
  j.labels = Json::object();
  j.timeout_s = timeout_s;
  j.input.stage = "noop";
  j.input.key = key;
  j.input.params = std::move(params);
  auto p = run::spool_paths(spool, key, attempt);
  run::make_attempt_dirs(p);
  j.input.work_dir = p.work_dir;
  j.input.artefact_dir = p.artefact_dir;
  return j;
}

std::vector<Event> wait_events(run::LocalExecutor& ex, std::size_t n, double max_s = 20) {
  std::vector<Event> out;
  auto t0 = std::chrono::steady_clock::now();
  while (out.size() < n &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < max_s) {
    for (auto& e : ex.poll(0.05)) out.push_back(std::move(e));
  }
  return out;
}

const Event* find(const std::vector<Event>& ev, const std::string& key) {
  for (const auto& e : ev)
    if (e.key == key) return &e;
  return nullptr;
}

run::LocalExecutor make(const ScratchDir& d, std::size_t slots) {
  run::LocalExecutorOptions o;
  o.slots = slots;
  o.spool = d.path;
  o.exe = DPIFLOW_BIN;
  return run::LocalExecutor(o);
}

TEST(LocalExecutor, RunsTasksAndReusesWorkers) {
  ScratchDir d;
  run::LocalExecutorOptions o{2, d.path, DPIFLOW_BIN, "", {}};
  run::LocalExecutor ex(o);
  for (int round = 0; round < 3; ++round) {
    std::vector<run::Job> jobs;
    jobs.push_back(noop_job(d.path, "a" + std::to_string(round), 1, noop(1.5)));
    jobs.push_back(noop_job(d.path, "b" + std::to_string(round), 1, noop(2.5)));
    ex.submit(std::move(jobs));
    auto ev = wait_events(ex, 2);
    ASSERT_EQ(ev.size(), 2u);
    for (const auto& e : ev) {
      ASSERT_EQ(e.kind, EventKind::Finished) << e.error;
      ASSERT_TRUE(e.output);
      EXPECT_DOUBLE_EQ(e.output->result["x"].get<double>(), e.key[0] == 'a' ? 1.5 : 2.5);
    }
  }
  EXPECT_EQ(ex.workers_started(), 2u);  // long-lived: no process per task
  EXPECT_EQ(ex.running(), 0u);
}

TEST(LocalExecutor, CrashFailsOnlyThatTaskAndTheWorkerIsReplaced) {
  ScratchDir d;
  run::LocalExecutorOptions o{2, d.path, DPIFLOW_BIN, "", {}};
  run::LocalExecutor ex(o);
  std::vector<run::Job> jobs;
  jobs.push_back(noop_job(d.path, "crash", 1, noop(0, {{"crash", true}})));
  jobs.push_back(noop_job(d.path, "fine", 1, noop(3, {{"sleep", 0.2}})));
  ex.submit(std::move(jobs));
  auto ev = wait_events(ex, 2);
  ASSERT_EQ(ev.size(), 2u);
  const Event* c = find(ev, "crash");
  const Event* f = find(ev, "fine");
  ASSERT_TRUE(c && f);
  EXPECT_EQ(c->kind, EventKind::Crashed);
  EXPECT_NE(c->error.find("SIGABRT"), std::string::npos) << c->error;
  EXPECT_NE(c->error.find("crash requested"), std::string::npos) << "stderr tail missing: " << c->error;
  EXPECT_EQ(f->kind, EventKind::Finished) << f->error;
  // The pool goes on: the next task gets a fresh worker.
  std::vector<run::Job> more;
  more.push_back(noop_job(d.path, "after", 1, noop(4)));
  more.push_back(noop_job(d.path, "after2", 1, noop(5)));
  ex.submit(std::move(more));
  auto ev2 = wait_events(ex, 2);
  ASSERT_EQ(ev2.size(), 2u);
  for (const auto& e : ev2) EXPECT_EQ(e.kind, EventKind::Finished) << e.error;
  EXPECT_EQ(ex.workers_started(), 3u);
}

TEST(LocalExecutor, TimeoutKillsTheWorkerGroup) {
  ScratchDir d;
  auto ex = make(d, 1);
  auto t0 = std::chrono::steady_clock::now();
  std::vector<run::Job> jobs;
  jobs.push_back(noop_job(d.path, "slow", 7, noop(0, {{"sleep", 30.0}}), 0.3));
  ex.submit(std::move(jobs));
  auto pids = ex.worker_pids();
  ASSERT_EQ(pids.size(), 1u);
  auto ev = wait_events(ex, 1, 10);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, EventKind::Timeout);
  EXPECT_EQ(ev[0].attempt, 7);
  EXPECT_NE(ev[0].error.find("timed out after 0.3 s"), std::string::npos) << ev[0].error;
  EXPECT_GE(took, 0.3);
  EXPECT_LT(took, 3.0);
  EXPECT_NE(::kill(pids[0], 0), 0) << "the timed-out worker is still alive";
}

TEST(LocalExecutor, NonFiniteResultFailsTheTask) {
  ScratchDir d;
  auto ex = make(d, 1);
  std::vector<run::Job> jobs;
  jobs.push_back(noop_job(d.path, "nan", 1, noop(0, {{"nan", true}})));
  ex.submit(std::move(jobs));
  auto ev = wait_events(ex, 1);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, EventKind::Failed);
  EXPECT_FALSE(ev[0].retryable);
  EXPECT_NE(ev[0].error.find("non-finite"), std::string::npos) << ev[0].error;
}

TEST(LocalExecutor, StageErrorIsNotRetryableAndCarriesStderr) {
  ScratchDir d;
  auto ex = make(d, 1);
  std::vector<run::Job> jobs;
  jobs.push_back(noop_job(d.path, "fail", 1, noop(0, {{"fail", true}})));
  ex.submit(std::move(jobs));
  auto ev = wait_events(ex, 1);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, EventKind::Failed);
  EXPECT_FALSE(ev[0].retryable);
  EXPECT_NE(ev[0].error.find("failure requested"), std::string::npos) << ev[0].error;
  EXPECT_NE(ev[0].error.find("noop: fail requested"), std::string::npos) << ev[0].error;
  EXPECT_EQ(ex.workers_started(), 1u);  // a stage error does not cost the worker
}

TEST(LocalExecutor, WorkerKilledFromOutsideIsReportedAsCrash) {
  ScratchDir d;
  auto ex = make(d, 1);
  std::vector<run::Job> jobs;
  jobs.push_back(noop_job(d.path, "victim", 1, noop(0, {{"sleep", 30.0}})));
  ex.submit(std::move(jobs));
  auto pids = ex.worker_pids();
  ASSERT_EQ(pids.size(), 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ::kill(pids[0], SIGKILL);  // as the OOM killer would
  auto ev = wait_events(ex, 1, 10);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, EventKind::Crashed);
  EXPECT_NE(ev[0].error.find("signal 9"), std::string::npos) << ev[0].error;
}

TEST(LocalExecutor, CancelAllKillsRunningWorkers) {
  ScratchDir d;
  auto ex = make(d, 2);
  std::vector<run::Job> jobs;
  jobs.push_back(noop_job(d.path, "c1", 1, noop(0, {{"sleep", 30.0}})));
  jobs.push_back(noop_job(d.path, "c2", 1, noop(0, {{"sleep", 30.0}})));
  ex.submit(std::move(jobs));
  auto pids = ex.worker_pids();
  auto ev = ex.cancel_all();
  ASSERT_EQ(ev.size(), 2u);
  for (const auto& e : ev) EXPECT_EQ(e.kind, EventKind::Cancelled);
  for (auto p : pids) EXPECT_NE(::kill(p, 0), 0);
  EXPECT_EQ(ex.running(), 0u);
}

}  // namespace
}  // namespace dpiflow::testing
