// The scheduler on hand-built workflows with an in-memory store: caching, failure propagation, fan-in
// tolerance, retries, timeouts, non-finite results, spool reconciliation, --rerun, interruption.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "engine/run/documents.hpp"
#include "engine/run/inline_executor.hpp"
#include "engine/run/local_executor.hpp"
#include "engine/run/scheduler.hpp"
#include "engine/run/signals.hpp"
#include "scheduler_harness.hpp"

namespace dpiflow::testing {
namespace {
namespace fs = std::filesystem;
using store::AttemptStatus;

ExecPolicy inline_policy() {
  ExecPolicy p;
  p.executor = "inline";
  return p;
}

TEST(Scheduler, RunsADagAndThenFindsEverythingCached) {
  Harness h;
  WfBuilder b;
  auto a1 = b.add("a", "noop", noop(1));
  auto a2 = b.add("a", "noop", noop(2));
  auto a3 = b.add("a", "noop", noop(3), {}, inline_policy());
  auto c = b.add("c", "noop", noop(10), {a1, a2, a3});
  auto d = b.add("d", "noop", noop(100), {c}, inline_policy());
  auto s = h.run(b.wf);
  EXPECT_EQ(s.exit_code(), 0) << s.format();
  EXPECT_EQ(s.total.done, 5u);
  EXPECT_DOUBLE_EQ(h.sum(c), 16);
  EXPECT_DOUBLE_EQ(h.sum(d), 116);
  EXPECT_EQ(h.store.count(AttemptStatus::Ok), 5);
  EXPECT_TRUE(fs::is_empty(h.store.spool_dir())) << "spool files of ingested tasks are removed";

  auto again = h.run(b.wf);
  EXPECT_EQ(again.exit_code(), 0);
  EXPECT_EQ(again.total.cached, 5u);
  EXPECT_EQ(again.total.done, 0u);
  EXPECT_EQ(h.store.attempts.size(), 5u) << "a cached task must not run again";
  EXPECT_EQ(h.store.median_queries, std::vector<std::string>{"noop"})
      << "the ETA's per-stage prior is read once per stage with work to run, and not for a cached run";
}

TEST(Scheduler, FailureSkipsDependentsAndIndependentWorkGoesOn) {
  Harness h;
  WfBuilder b;
  auto bad = b.add("a", "noop", noop(1, {{"fail", true}}));
  auto good = b.add("a", "noop", noop(2));
  auto down_bad = b.add("b", "noop", noop(0), {bad});
  auto down_good = b.add("b", "noop", noop(0), {good});
  auto down2 = b.add("c", "noop", noop(0), {down_bad});
  auto s = h.run(b.wf);
  EXPECT_EQ(s.exit_code(), 1);
  EXPECT_EQ(s.total.failed, 1u);
  EXPECT_EQ(s.total.skipped, 2u);
  EXPECT_EQ(s.total.done, 2u);
  EXPECT_TRUE(h.store.results.count(down_good));
  EXPECT_FALSE(h.store.results.count(down_bad));
  EXPECT_FALSE(h.store.results.count(down2));
  EXPECT_EQ(h.store.count(bad, AttemptStatus::Failed), 1);
  EXPECT_NE(h.store.last_attempt(bad)->info.error.find("failure requested"), std::string::npos);
  ASSERT_EQ(s.failures.size(), 1u);
  EXPECT_EQ(s.failures[0].key, bad);
}

TEST(Scheduler, FanInToleratesUpToUpstreamMinusMinInputsFailures) {
  Harness h;
  WfBuilder b;
  std::vector<std::string> ups;
  for (int i = 0; i < 5; ++i) ups.push_back(b.add("a", "noop", noop(i + 1, {{"fail", i < 2}})));
  // 5 inputs, 2 fail: min_inputs 3 tolerates it, min_inputs 4 does not, default (-1) does not.
  auto ok3 = b.add("g3", "noop", noop(0), ups, {}, 3);
  auto no4 = b.add("g4", "noop", noop(0), ups, {}, 4);
  auto def = b.add("gd", "noop", noop(0), ups);
  auto s = h.run(b.wf);
  EXPECT_EQ(s.exit_code(), 1);
  ASSERT_TRUE(h.store.results.count(ok3)) << s.format();
  EXPECT_DOUBLE_EQ(h.sum(ok3), 3 + 4 + 5);
  EXPECT_EQ(h.store.results.at(ok3).result["inputs"], 3);
  EXPECT_FALSE(h.store.results.count(no4));
  EXPECT_FALSE(h.store.results.count(def));
  EXPECT_EQ(s.total.skipped, 2u);
}

TEST(Scheduler, RetriesACrashingTaskPerPolicy) {
  Harness h;
  WfBuilder b;
  ExecPolicy p;
  p.retries = 2;
  auto crash = b.add("a", "noop", noop(0, {{"crash", true}}), {}, p);
  auto s = h.run(b.wf);
  EXPECT_EQ(s.exit_code(), 1);
  EXPECT_EQ(h.store.count(crash, AttemptStatus::Failed), 3);  // 1 + 2 retries
  EXPECT_NE(h.store.last_attempt(crash)->info.error.find("SIGABRT"), std::string::npos);
  EXPECT_EQ(s.total.failed_attempts, 3u);
}

TEST(Scheduler, RetryRecoversAFlakyCommand) {
  Harness h;
  // Fails the first time (creates a marker), succeeds the second.
  auto marker = h.dir.path + "/marker";
  auto script = h.dir.file("flaky.sh",
                           "#!/bin/sh\ncat >/dev/null\nif [ ! -e " + marker + " ]; then touch " + marker +
                               "; echo first attempt fails >&2; exit 3; fi\necho '{\"v\": 42}'\n",
                           true);
  WfBuilder b;
  ExecPolicy p;
  p.retries = 1;
  auto k = b.add("cmd", "command", Json{{"command", {script}}}, {}, p);
  auto s = h.run(b.wf);
  EXPECT_EQ(s.exit_code(), 0) << s.format();
  EXPECT_EQ(h.store.count(k, AttemptStatus::Failed), 1);
  EXPECT_EQ(h.store.count(k, AttemptStatus::Ok), 1);
  EXPECT_EQ(h.store.results.at(k).result["v"], 42);
  bool tail = false;
  for (const auto& a : h.store.attempts)
    if (a.info.status == AttemptStatus::Failed)
      tail = a.info.error.find("first attempt fails") != std::string::npos;
  EXPECT_TRUE(tail) << "the failed attempt records the stderr tail";
}

TEST(Scheduler, StageErrorIsNotRetried) {
  Harness h;
  WfBuilder b;
  ExecPolicy p;
  p.retries = 3;
  auto k = b.add("a", "noop", noop(0, {{"fail", true}}), {}, p);
  h.run(b.wf);
  EXPECT_EQ(h.store.count(k, AttemptStatus::Failed), 1);
}

TEST(Scheduler, TimeoutIsRecordedAndOthersFinish) {
  Harness h;
  WfBuilder b;
  ExecPolicy p;
  p.timeout_s = 0.3;
  auto slow = b.add("a", "noop", noop(0, {{"sleep", 20.0}}), {}, p);
  auto fast = b.add("a", "noop", noop(1));  // no timeout: a loaded machine may take > 0.3 s to start a worker
  auto t0 = std::chrono::steady_clock::now();
  auto s = h.run(b.wf);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  EXPECT_EQ(h.store.count(slow, AttemptStatus::Timeout), 1);
  EXPECT_TRUE(h.store.results.count(fast));
  EXPECT_EQ(s.total.failed, 1u);
}

TEST(Scheduler, NonFiniteResultFailsInBothExecutors) {
  Harness h;
  WfBuilder b;
  auto k1 = b.add("a", "noop", noop(0, {{"nan", true}}));
  auto k2 = b.add("b", "noop", noop(0, {{"nan", true}}), {}, inline_policy());
  auto s = h.run(b.wf);
  EXPECT_EQ(s.total.failed, 2u);
  EXPECT_TRUE(h.store.results.empty());
  for (const auto& k : {k1, k2})
    EXPECT_NE(h.store.last_attempt(k)->info.error.find("non-finite"), std::string::npos);
}

TEST(Scheduler, LostAttemptWithValidResultFileIsIngestedNotRecomputed) {
  Harness h;
  WfBuilder b;
  auto k1 = b.add("a", "noop", noop(5));
  auto k2 = b.add("a", "noop", noop(6));
  auto k3 = b.add("b", "noop", noop(1), {k1, k2});
  // A dead coordinator left: attempt 1 of k1 running with a finished result file in the spool (its result is
  // deliberately unlike what a recomputation gives, to tell the two apart); attempt 2 of k2 running with only
  // a half-written tmp file.
  store::AttemptInfo running;
  running.status = AttemptStatus::Running;
  ASSERT_EQ(h.store.begin_attempt(k1, running), 1);
  ASSERT_EQ(h.store.begin_attempt(k2, running), 2);
  auto spool = h.store.spool_dir();
  run::ResultFile r;
  r.key = k1;
  r.attempt = 1;
  r.ok = true;
  r.output.result = Json{{"x", 5.0}, {"sum", 500.0}, {"inputs", 0}};
  run::write_file_atomic(run::spool_paths(spool, k1, 1).result, run::result_to_json(r).dump());
  auto half = run::spool_paths(spool, k2, 2).result + ".tmp";
  std::ofstream(half) << "{\"key\": \"" << k2 << "\", \"attem";

  auto s = h.run(b.wf);
  EXPECT_EQ(s.exit_code(), 0) << s.format();
  EXPECT_EQ(s.lost, 2u);
  EXPECT_EQ(s.reconciled, 1u);
  EXPECT_DOUBLE_EQ(h.sum(k1), 500.0) << "the spool's result was ingested, not recomputed";
  EXPECT_EQ(h.store.count(k1, AttemptStatus::Ok), 1);
  EXPECT_EQ(h.store.attempts.size(), 4u);  // 2 old + k2 again + k3; none for k1
  EXPECT_EQ(h.store.count(k2, AttemptStatus::Lost), 1);
  EXPECT_EQ(h.store.count(k2, AttemptStatus::Ok), 1);
  EXPECT_DOUBLE_EQ(h.sum(k3), 1 + 500 + 6);
  EXPECT_FALSE(fs::exists(half)) << "half-written tmp files are deleted";
}

TEST(Scheduler, RerunRecomputesAStageAndItsDependentsOnly) {
  Harness h;
  WfBuilder b;
  auto a = b.add("a", "noop", noop(1));
  auto other = b.add("o", "noop", noop(2));
  auto c = b.add("c", "noop", noop(3), {a});
  h.run(b.wf);
  h.opt.rerun = {"a"};
  auto s = h.run(b.wf);
  EXPECT_EQ(s.total.done, 2u);
  EXPECT_EQ(s.total.cached, 1u);
  EXPECT_EQ(h.store.count(a, AttemptStatus::Ok), 2);
  EXPECT_EQ(h.store.count(c, AttemptStatus::Ok), 2);
  EXPECT_EQ(h.store.count(other, AttemptStatus::Ok), 1);
}

// Ready tasks go in a depth-first post-order from the end results: the second group's inputs wait until the
// first group's result has run (a first-in first-out queue would run all four inputs first).
TEST(Scheduler, FinishesOneResultsUpstreamBeforeTheNext) {
  Harness h;
  h.opt.jobs = 1;
  h.opt.ingest_batch = 1;
  WfBuilder b;
  auto a1 = b.add("a", "noop", noop(1));
  auto a2 = b.add("a", "noop", noop(2));
  auto a3 = b.add("a", "noop", noop(3));
  auto a4 = b.add("a", "noop", noop(4));
  auto r1 = b.add("r", "noop", noop(0), {a1, a2});
  auto r2 = b.add("r", "noop", noop(0), {a3, a4});
  auto s = h.run(b.wf);
  ASSERT_EQ(s.exit_code(), 0) << s.format();
  std::vector<std::string> order;
  for (const auto& at : h.store.attempts) order.push_back(at.key);
  EXPECT_EQ(order, (std::vector<std::string>{a1, a2, r1, a3, a4, r2}));
  EXPECT_DOUBLE_EQ(h.sum(r1), 3);
  EXPECT_DOUBLE_EQ(h.sum(r2), 7);
}

TEST(Scheduler, IngestsInBatchesWithOneDoneKeysQuery) {
  Harness h;
  WfBuilder b;
  for (int i = 0; i < 1000; ++i) b.add("a", "noop", noop(i), {}, inline_policy());
  auto s = h.run(b.wf);
  EXPECT_EQ(s.total.done, 1000u);
  EXPECT_EQ(h.store.done_queries, 1);
  EXPECT_LE(h.store.max_batch, h.opt.ingest_batch);
  EXPECT_GT(h.store.max_batch, 1u);
  EXPECT_LT(h.store.ingest_calls, 1000 / 2);
}

TEST(Scheduler, StoreRefusingOneResultFailsOnlyThatTask) {
  Harness h;
  WfBuilder b;
  std::vector<std::string> keys;
  for (int i = 0; i < 10; ++i) keys.push_back(b.add("a", "noop", noop(i), {}, inline_policy()));
  h.store.refuse_key = keys[4];
  auto s = h.run(b.wf);
  EXPECT_EQ(s.total.done, 9u);
  EXPECT_EQ(s.total.failed, 1u);
  EXPECT_NE(h.store.last_attempt(keys[4])->info.error.find("store refused"), std::string::npos);
}

TEST(Scheduler, StopRequestCancelsRunningTasksAndKeepsFinishedOnes) {
  Harness h;
  WfBuilder b;
  auto quick = b.add("q", "noop", noop(1));
  std::vector<std::string> slow;
  for (int i = 0; i < 4; ++i) slow.push_back(b.add("s", "noop", noop(i, {{"sleep", 20.0}}), {quick}));
  // Stop once two of the slow tasks have been handed to workers (their input documents are in the spool), not
  // after a fixed delay: under a sanitizer on a loaded machine the quick task alone can take longer than
  // that.
  const std::string spool = h.store.spool_dir();
  std::thread stopper([&slow, spool] {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    while (std::chrono::steady_clock::now() < deadline) {
      int launched = 0;
      std::error_code ec;
      for (const auto& e : std::filesystem::directory_iterator(spool, ec)) {
        const std::string f = e.path().filename().string();
        for (const auto& k : slow) launched += f.rfind(k + ".", 0) == 0 && f.ends_with(".input.json");
      }
      if (launched >= 2) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    run::request_stop(2);
  });
  auto t0 = std::chrono::steady_clock::now();
  auto s = h.run(b.wf);
  stopper.join();
  run::clear_stop();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 18.0)
      << "the slow tasks sleep 20 s: they must have been cancelled";
  EXPECT_TRUE(s.interrupted);
  EXPECT_EQ(s.exit_code(), 130);
  EXPECT_TRUE(h.store.results.count(quick));
  EXPECT_EQ(h.store.count(AttemptStatus::Cancelled), 2);  // -j 2: two were running
  EXPECT_EQ(h.store.count(AttemptStatus::Running), 0);
  EXPECT_EQ(s.total.not_run, 4u);
}

TEST(Scheduler, UnknownExecutorFailsTheTaskWithAMessage) {
  Harness h;
  WfBuilder b;
  ExecPolicy p;
  p.executor = "slurm";
  auto k = b.add("a", "noop", noop(0), {}, p);
  auto d = b.add("b", "noop", noop(0), {k});
  auto s = h.run(b.wf);
  EXPECT_EQ(s.total.failed, 1u);
  EXPECT_EQ(s.total.skipped, 1u);
  ASSERT_EQ(s.failures.size(), 1u);
  EXPECT_NE(s.failures[0].error.find("slurm"), std::string::npos);
  (void)d;
}

// The same when the task becomes ready only after its upstream ran: its dependents are skipped, not left
// waiting (counted as not run).
TEST(Scheduler, UnknownExecutorAfterAnUpstreamSkipsItsDependents) {
  Harness h;
  WfBuilder b;
  ExecPolicy p;
  p.executor = "slurm";
  auto a = b.add("a", "noop", noop(1));
  auto x = b.add("x", "noop", noop(0), {a}, p);
  b.add("y", "noop", noop(0), {x});
  auto s = h.run(b.wf);
  EXPECT_EQ(s.total.done, 1u) << s.format();
  EXPECT_EQ(s.total.failed, 1u) << s.format();
  EXPECT_EQ(s.total.skipped, 1u) << s.format();
  EXPECT_EQ(s.total.not_run, 0u) << s.format();
}

}  // namespace
}  // namespace dpiflow::testing
