// The Slurm executor on a real Slurm (.ci/slurm-local brings up a one-node cluster on localhost; CI sets
// DPIFLOW_REQUIRE_SLURM=1, so there a missing Slurm fails these tests instead of skipping them).
//   - a campaign of every real stage (60+ tasks) gives, column by column, the tables of the local executor,
//     in at most one sbatch call per wave of ready tasks;
//   - an array's throttle (max_running) holds;
//   - a coordinator killed while its arrays run is restarted: the jobs still queued are adopted, those that
//     ended are ingested, nothing is submitted twice;
//   - an array element killed by a signal is retried per the task's policy, every attempt recorded;
//   - Ctrl-C cancels the jobs (or, with --detach, leaves them for the next run to adopt).
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <regex>
#include <set>
#include <thread>

#include "../cli/view_tables.hpp"
#include "engine/run/slurm_client.hpp"

namespace dpiflow::testing {
namespace {

// Skip (or, in CI, fail) when no Slurm answers.
#define REQUIRE_SLURM()                                                                               \
  do {                                                                                                \
    std::string why;                                                                                  \
    if (!run::SlurmClient{}.available(&why)) {                                                        \
      if (std::getenv("DPIFLOW_REQUIRE_SLURM")) FAIL() << "DPIFLOW_REQUIRE_SLURM is set but " << why; \
      GTEST_SKIP() << "no Slurm here (" << why << "); `bash .ci/slurm-local up` starts a local one";  \
    }                                                                                                 \
  } while (0)

// Every real stage, 65 tasks: a coating, 27 impacts, their surface, 18 inhaler runs and their dispersions;
// 4 tasks per array element (a job's start costs the local Slurm about a second).
const char* kRealCampaign = R"(campaign: cluster
store: cluster.sqlite
executor: {type: slurm, pack: 4}
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      drug_fraction_scale: 0.05
      stiffness: reduced
    sweep:
      velocity: [2 m/s, 8 m/s, 16 m/s]
      angle: [15 deg, 45 deg, 90 deg]
      orientation: [0, 1, 2]
  surface:
    stage: surface
    needs: impact
    group_by: carrier.diameter
  inhaler:
    stage: inhaler
    params:
      carrier: {count: 40, diameter: 100 um}
      end_time: 0.3 s
    sweep:
      inlet_velocity: [25 m/s, 30 m/s, 35 m/s, 40 m/s, 45 m/s, 50 m/s]
      seed: [1, 2, 3]
  dispersion:
    stage: dispersion
    needs: [inhaler, surface]
    match: carrier.diameter
)";

// A program for the command stage that sleeps `seconds` and reports when it ran.
const char* kSleeper = R"SH(#!/bin/sh
doc=$(cat)
s=$(printf '%s' "$doc" | sed -n 's/.*"seconds":\([0-9.]*\).*/\1/p')
start=$(date +%s.%N)
sleep "${s:-1}"
printf '{"start": %s, "end": %s}\n' "$start" "$(date +%s.%N)"
)SH";

std::string sleeper_campaign(int n, double seconds, const std::string& extra) {
  std::string s =
      "campaign: sleepers\nstore: sleepers.sqlite\ntasks:\n  nap:\n    stage: command\n"
      "    params:\n      command: [./sleeper.sh]\n      seconds: " +
      std::to_string(seconds) + "\n    sweep:\n      i: [";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + std::to_string(i);
  return s + "]\n" + extra;
}

// The sleeper program and a campaign of `n` of its tasks in `d`; returns the workflow's path.
std::string sleepers(const ScratchDir& d, int n, double seconds, const std::string& extra) {
  d.file("sleeper.sh", kSleeper);
  std::filesystem::permissions(d.path + "/sleeper.sh", std::filesystem::perms::owner_all);
  return d.file("wf.yaml", sleeper_campaign(n, seconds, extra));
}

int count_of(const std::string& store, const std::string& query) {
  const auto c = sql_cell(store, query);
  return c.empty() ? -1 : std::stoi(c);
}

// "slurm: N sbatch call(s)" in a run's summary; -1 if absent.
int sbatch_calls(const std::string& out) {
  std::smatch m;
  static const std::regex re("slurm: ([0-9]+) sbatch call");
  return std::regex_search(out, m, re) ? std::stoi(m[1]) : -1;
}

// Elements still in the queue of the arrays this store's attempts went to (other tests may run arrays too).
std::size_t queued_jobs(const std::string& store) {
  auto ids = dpiflow({"sql", "--store", store, "SELECT DISTINCT job_id FROM attempt", "--format", "csv"});
  std::set<std::string> arrays;
  for (const auto& l : csv_lines(ids.out))
    if (auto e = run::split_element_id(l)) arrays.insert(e->first);
  auto queue = run::SlurmClient{}.queue({arrays.begin(), arrays.end()});
  EXPECT_TRUE(queue) << "squeue failed";
  return queue ? queue->size() : 0;
}

void wait_until_queue_empty(const std::string& store, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (queued_jobs(store) > 0 &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s)
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
}

struct Background {
  pid_t pid = -1;
  std::string out, err;
  int wait() {
    int st = 0;
    ::waitpid(pid, &st, 0);
    pid = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  }
  ~Background() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

Background start_run(const ScratchDir& d, const std::vector<std::string>& args) {
  Background b;
  b.out = d.path + "/run.out";
  b.err = d.path + "/run.err";
  b.pid = spawn_dpiflow(args, d.path, b.out, b.err);
  return b;
}

// Waits until `query` on the store gives at least `n` (the store may not exist yet).
bool wait_for(const std::string& store, const std::string& query, int n, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    if (std::filesystem::exists(store)) {
      auto r = dpiflow({"sql", "--store", store, query, "--format", "csv"});
      auto l = csv_lines(r.out);
      if (r.code == 0 && l.size() > 1 && std::stoi(l[1]) >= n) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return false;
}

TEST(SlurmCluster, ARealCampaignGivesTheTablesOfTheLocalExecutor) {
  REQUIRE_SLURM();
  ScratchDir local, cluster;
  const auto wf_local = local.file("wf.yaml", kRealCampaign);
  const auto wf_cluster = cluster.file("wf.yaml", kRealCampaign);
  auto r0 = dpiflow({"run", wf_local, "-j", "2", "-q", "--executor", "local"});
  ASSERT_EQ(r0.code, 0) << r0.out << r0.err;
  auto r1 = dpiflow({"run", wf_cluster, "-q"});
  ASSERT_EQ(r1.code, 0) << r1.out << r1.err;
  const auto store = cluster.path + "/cluster.sqlite";
  const int tasks = count_of(store, "SELECT count(*) FROM task");
  EXPECT_EQ(tasks, 65);
  EXPECT_EQ(count_of(store, "SELECT count(*) FROM attempt WHERE executor = 'slurm' AND status = 'ok'"),
            tasks);
  EXPECT_EQ(count_of(store, "SELECT count(*) FROM attempt WHERE job_id NOT GLOB '[0-9]*_[0-9]*'"), 0);
  // Waves of ready tasks: the coating and the inhaler runs; the impacts; the surface; the dispersions. One
  // array each (a wave may split in two where its tasks become ready more than `gather` apart).
  const int calls = sbatch_calls(r1.out);
  EXPECT_GE(calls, 4) << r1.out;
  EXPECT_LE(calls, 6) << r1.out;
  expect_same_tables(final_tables(wf_local, local.path + "/cluster.sqlite"), final_tables(wf_cluster, store),
                     "slurm against local");
  EXPECT_EQ(sql_cell(store, "PRAGMA integrity_check"), "ok");
  EXPECT_FALSE(std::filesystem::exists(cluster.path + "/cluster.sqlite.spool/slurm") &&
               !std::filesystem::is_empty(cluster.path + "/cluster.sqlite.spool/slurm"))
      << "the arrays' files are removed once their jobs are ingested";
}

TEST(SlurmCluster, ArraysAreChunkedAndThrottled) {
  REQUIRE_SLURM();
  ScratchDir d;
  // 12 tasks, 2 per element (6 elements), at most 2 elements at a time.
  const auto wf = sleepers(d, 12, 0.5, "    executor: {type: slurm, pack: 2, max_running: 2}\n");
  auto r = dpiflow({"run", wf, "-q"}, d.path);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(sbatch_calls(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("12 task(s) in 6 array element(s)"), std::string::npos) << r.out;
  auto q = dpiflow({"sql", "--store", d.path + "/sleepers.sqlite",
                    "SELECT json_extract(result, '$.start'), json_extract(result, '$.end') FROM result",
                    "--format", "csv"});
  ASSERT_EQ(q.code, 0) << q.err;
  auto rows = csv_lines(q.out);
  ASSERT_EQ(rows.size(), 13u) << q.out;
  std::vector<std::pair<double, double>> spans;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    auto c = csv_split(rows[i]);
    ASSERT_EQ(c.size(), 2u) << rows[i];
    spans.emplace_back(std::stod(c[0]), std::stod(c[1]));
  }
  int most = 0;  // the largest number of tasks running at one instant
  for (const auto& [s, e] : spans) {
    int n = 0;
    for (const auto& [s2, e2] : spans) n += s2 <= s && s < e2;
    most = std::max(most, n);
  }
  EXPECT_LE(most, 2) << "the throttle max_running: 2 was not respected";
  EXPECT_GE(most, 1);

  ScratchDir d2;  // 5 tasks in arrays of at most 2 elements: 3 sbatch calls
  const auto wf2 = sleepers(d2, 5, 0.1, "    executor: {type: slurm, array_size: 2}\n");
  auto r2 = dpiflow({"run", wf2, "-q"}, d2.path);
  ASSERT_EQ(r2.code, 0) << r2.out << r2.err;
  EXPECT_EQ(sbatch_calls(r2.out), 3) << r2.out;
  EXPECT_NE(r2.out.find("5 task(s) in 5 array element(s)"), std::string::npos) << r2.out;
}

const char* kSubmitted = "SELECT count(*) FROM attempt WHERE job_id GLOB '[0-9]*_[0-9]*'";

TEST(SlurmCluster, AKilledCoordinatorAdoptsItsQueuedJobsAndSubmitsNothingTwice) {
  REQUIRE_SLURM();
  ScratchDir d;
  const auto wf = sleepers(d, 6, 1.0, "    executor: {type: slurm, max_running: 1}\n");
  const auto store = d.path + "/sleepers.sqlite";
  {
    Background run = start_run(d, {"run", wf, "-q"});
    ASSERT_TRUE(wait_for(store, kSubmitted, 6, 60)) << slurp_file(run.err);
    ASSERT_TRUE(wait_for(store, "SELECT count(*) FROM result", 1, 60)) << slurp_file(run.err);
    ::kill(run.pid, SIGKILL);
    run.wait();
  }
  ASSERT_GT(queued_jobs(store), 0u) << "the array should still be running after its coordinator died";
  auto r = dpiflow({"run", wf, "-q"}, d.path);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("adopted"), std::string::npos) << r.out;
  EXPECT_EQ(sbatch_calls(r.out), 0) << r.out;
  EXPECT_EQ(count_of(store, "SELECT count(*) FROM attempt"), 6) << "a task was submitted twice";
  EXPECT_EQ(count_of(store, "SELECT count(*) FROM attempt WHERE status = 'ok'"), 6);
  EXPECT_EQ(count_of(store, "SELECT count(*) FROM result"), 6);
}

TEST(SlurmCluster, JobsThatEndedWhileNoCoordinatorRanAreIngestedNotRerun) {
  REQUIRE_SLURM();
  ScratchDir d;
  const auto wf = sleepers(d, 4, 0.5, "    executor: {type: slurm}\n");
  const auto store = d.path + "/sleepers.sqlite";
  {
    Background run = start_run(d, {"run", wf, "-q"});
    ASSERT_TRUE(wait_for(store, kSubmitted, 4, 60)) << slurp_file(run.err);
    ::kill(run.pid, SIGKILL);
    run.wait();
  }
  wait_until_queue_empty(store, 60);
  auto r = dpiflow({"run", wf, "-q"}, d.path);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_LE(sbatch_calls(r.out), 0) << r.out;
  EXPECT_EQ(count_of(store, "SELECT count(*) FROM attempt"), 4) << "a task was submitted twice";
  EXPECT_EQ(count_of(store, "SELECT count(*) FROM attempt WHERE status = 'ok' AND executor = 'slurm'"), 4);
  EXPECT_EQ(count_of(store, "SELECT count(*) FROM result"), 4);
}

TEST(SlurmCluster, AKilledArrayElementIsRetriedAndEveryAttemptRecorded) {
  REQUIRE_SLURM();
  ScratchDir d;
  const auto wf = sleepers(d, 3, 0.2, "    executor: slurm\n    retries: 1\n");
  const auto store = d.path + "/sleepers.sqlite";
  ::setenv("DPIFLOW_FAULT_KILL_WORKER", ("command:" + d.path + "/killed").c_str(), 1);
  auto r = dpiflow({"run", wf, "-q"}, d.path);
  ::unsetenv("DPIFLOW_FAULT_KILL_WORKER");
  ASSERT_TRUE(std::filesystem::exists(d.path + "/killed")) << "no array element was killed";
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(count_of(store, "SELECT count(*) FROM attempt"), 4);
  EXPECT_EQ(count_of(store, "SELECT count(*) FROM attempt WHERE status = 'ok'"), 3);
  EXPECT_EQ(count_of(store,
                     "SELECT count(*) FROM attempt WHERE status = 'failed' AND error LIKE "
                     "'%array element%' AND job_id GLOB '[0-9]*_[0-9]*'"),
            1)
      << sql_cell(store, "SELECT error FROM attempt WHERE status = 'failed'");
  EXPECT_EQ(
      count_of(store, "SELECT count(*) FROM (SELECT key FROM attempt GROUP BY key HAVING count(*) = 2)"), 1);
}

TEST(SlurmCluster, InterruptCancelsTheJobsOrWithDetachLeavesThemToTheNextRun) {
  REQUIRE_SLURM();
  for (const bool detach : {false, true}) {
    SCOPED_TRACE(detach ? "--detach" : "cancel");
    ScratchDir d;
    const auto wf = sleepers(d, 4, 2.0, "    executor: {type: slurm, max_running: 1}\n");
    const auto store = d.path + "/sleepers.sqlite";
    std::vector<std::string> args{"run", wf};
    if (detach) args.push_back("--detach");
    Background run = start_run(d, args);
    ASSERT_TRUE(wait_for(store, kSubmitted, 4, 60)) << slurp_file(run.err);
    ::kill(run.pid, SIGINT);
    EXPECT_EQ(run.wait(), 130);
    const auto err = slurp_file(run.err);
    if (!detach) {
      EXPECT_NE(err.find("cancelling"), std::string::npos) << err;
      wait_until_queue_empty(store, 30);
      EXPECT_EQ(queued_jobs(store), 0u);
      EXPECT_EQ(count_of(store, "SELECT count(*) FROM attempt WHERE status = 'running'"), 0);
      EXPECT_GE(count_of(store, "SELECT count(*) FROM attempt WHERE status = 'cancelled'"), 1);
    } else {
      EXPECT_NE(err.find("--detach"), std::string::npos) << err;
      EXPECT_GT(queued_jobs(store), 0u);
      EXPECT_GE(count_of(store, "SELECT count(*) FROM attempt WHERE status = 'running'"), 1);
      auto status = dpiflow({"status", "-w", wf}, d.path);
      EXPECT_EQ(status.code, 0) << status.err;
      const auto array = run::split_element_id(
          sql_cell(store, "SELECT job_id FROM attempt WHERE status = 'running' LIMIT 1"));
      ASSERT_TRUE(array);
      EXPECT_NE(status.out.find("slurm jobs"), std::string::npos) << status.out;
      EXPECT_NE(status.out.find(array->first), std::string::npos) << status.out;
      auto r = dpiflow({"run", wf, "-q"}, d.path);
      ASSERT_EQ(r.code, 0) << r.out << r.err;
      EXPECT_EQ(sbatch_calls(r.out), 0) << r.out;
      EXPECT_EQ(count_of(store, "SELECT count(*) FROM attempt"), 4);
    }
  }
}

}  // namespace
}  // namespace dpiflow::testing
