// End to end through the `dpiflow` binary: run, resume, plan, failures, signals, the command stage.
#include <gtest/gtest.h>

#include "cli_util.hpp"

namespace dpiflow::testing {
namespace {

// The first three numbers of the row of `name` in a plan or run summary table.
std::vector<long> row(const std::string& table, const std::string& name) {
  std::istringstream in(table);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string first;
    ls >> first;
    if (first != name) continue;
    std::vector<long> v;
    long x;
    while (v.size() < 3 && ls >> x) v.push_back(x);
    return v;
  }
  return {};
}

const char* kDag = R"(campaign: e2e
store: e2e.sqlite
tasks:
  a:
    stage: noop
    params: {sleep: 10 ms}
    sweep: {x: [1, 2, 3, 4], sleep: [10 ms, 20 ms]}
  b:
    stage: noop
    needs: a
    group_by: sleep
    params: {x: 100}
  c:
    stage: noop
    needs: b
    executor: inline
    params: {x: 1000}
)";

TEST(CliRun, RunsThenResumesFromCacheThenPlansAChange) {
  ScratchDir d;
  auto wf = d.file("wf.yaml", kDag);
  auto r = dpiflow({"run", wf, "-j", "2"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("finished"), std::string::npos) << r.out;
  // a: 8 tasks, b: 2 (one per sleep), c: 2.
  auto again = dpiflow({"run", wf, "-j", "2"});
  ASSERT_EQ(again.code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("all"), std::string::npos);
  auto plan = dpiflow({"plan", wf});
  ASSERT_EQ(plan.code, 0) << plan.err;
  EXPECT_EQ(row(plan.out, "all"), (std::vector<long>{12, 12, 0})) << plan.out;

  // One more level of x: only the new points and what depends on them run.
  std::string more = kDag;
  more.replace(more.find("[1, 2, 3, 4]"), 12, "[1, 2, 3, 4, 5]");
  d.file("wf.yaml", more);
  auto plan2 = dpiflow({"plan", wf, "-j", "2"});
  ASSERT_EQ(plan2.code, 0) << plan2.err;
  EXPECT_EQ(row(plan2.out, "a"), (std::vector<long>{10, 8, 2})) << plan2.out;
  EXPECT_EQ(row(plan2.out, "b"), (std::vector<long>{2, 0, 2})) << plan2.out;
  EXPECT_NE(plan2.out.find("2 to run: parameters differ in x"), std::string::npos) << plan2.out;
  EXPECT_NE(plan2.out.find("2 to run: upstream differs (a)"), std::string::npos) << plan2.out;
  auto r3 = dpiflow({"run", wf, "-j", "2"});
  ASSERT_EQ(r3.code, 0) << r3.out << r3.err;
  EXPECT_EQ(row(r3.out, "all"), (std::vector<long>{14, 8, 6})) << r3.out;  // total, cached, done
  auto n =
      dpiflow({"sql", "--store", d.path + "/e2e.sqlite", "SELECT count(*) FROM attempt", "--format", "csv"});
  EXPECT_NE(n.out.find("18"), std::string::npos) << "12 + 6 attempts in all:\n" << n.out;
  // status: the 6 computed by the last run are done, the 8 it found in the store are cached
  auto st = dpiflow({"status", "-w", wf, "--format", "csv"});
  ASSERT_EQ(st.code, 0) << st.err;
  EXPECT_NE(st.out.find("stage,total,done,cached,running,failed,pending"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("noop,14,6,8,0,0,0"), std::string::npos) << st.out;
}

// Two campaigns in one store: with -w, `status` and `query` show the workflow's campaign unless told
// --all-campaigns (a workflow's results are what its header's commands print).
TEST(CliRun, WorkflowOptionScopesStatusAndQueryToItsCampaign) {
  ScratchDir d;
  auto wa = d.file("a.yaml",
                   "campaign: ca\nstore: s.sqlite\ntasks:\n  t:\n    stage: noop\n    sweep: {x: [1, 2]}\n");
  auto wb = d.file(
      "b.yaml", "campaign: cb\nstore: s.sqlite\ntasks:\n  t:\n    stage: noop\n    sweep: {x: [3, 4, 5]}\n");
  auto wc = d.file("c.yaml", "campaign: cc\nstore: s.sqlite\ntasks:\n  t:\n    stage: noop\n");
  ASSERT_EQ(dpiflow({"run", wa}).code, 0);
  ASSERT_EQ(dpiflow({"run", wb}).code, 0);
  auto a = dpiflow({"status", "-w", wa, "--format", "csv"});
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_NE(a.out.find("noop,2,"), std::string::npos) << a.out;
  auto b = dpiflow({"status", "-w", wb, "--format", "csv"});
  EXPECT_NE(b.out.find("noop,3,"), std::string::npos) << b.out;
  auto all = dpiflow({"status", "-w", wa, "--all-campaigns", "--format", "csv"});
  ASSERT_EQ(all.code, 0) << all.err;
  EXPECT_NE(all.out.find("noop,5,"), std::string::npos) << all.out;
  // A workflow whose campaign has not run yet: its (empty) campaign, named in the error, not the others'
  // rows.
  auto q = dpiflow({"query", "impact", "-w", wc});
  EXPECT_EQ(q.code, 2) << q.out;
  EXPECT_NE(q.err.find("'cc'"), std::string::npos) << q.err;
  EXPECT_EQ(dpiflow({"export", "impact", "-w", wc}).code, 2) << "export -w takes the workflow's campaign too";
  EXPECT_NE(dpiflow({"query", "impact", "-w", wc, "--all-campaigns", "--campaign", "ca"}).code, 0);
  EXPECT_EQ(dpiflow({"query", "impact", "-w", wc, "--all-campaigns"}).code, 0);
}

// `tradeoff` reads the workflow's campaign through the query layer: its columns are checked against the view
// (exit 2 naming the column), a campaign without rows of the view gives the header and no rows.
TEST(CliRun, TradeoffChecksItsColumnsAgainstTheView) {
  ScratchDir d;
  auto wa = d.file("a.yaml",
                   "campaign: ca\nstore: s.sqlite\ntasks:\n  t:\n    stage: noop\n    sweep: {x: [1, 2]}\n");
  ASSERT_EQ(dpiflow({"run", wa}).code, 0);
  auto ok = dpiflow({"tradeoff", "impact", "-w", wa, "--by", "dt_s", "--responses", "fpf_loaded,rpf_loaded",
                     "--cost", "cpu_s,steps", "--format", "csv"});
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(
      ok.out.find("dt_s,n,reference,mean_fpf_loaded,sd_fpf_loaded,delta_fpf_loaded,z_fpf_loaded,"
                  "mean_rpf_loaded,sd_rpf_loaded,delta_rpf_loaded,z_rpf_loaded,median_cpu_s,ratio_cpu_s,"
                  "median_steps,ratio_steps\r\n"),
      std::string::npos)
      << ok.out;
  auto bad = dpiflow({"tradeoff", "impact", "-w", wa, "--by", "dt_ss", "--responses", "fpf_loaded"});
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.err.find("dt_ss"), std::string::npos) << bad.err;
  EXPECT_EQ(dpiflow({"tradeoff", "impact", "-w", wa, "--responses", "fpf_loaded"}).code, 2)
      << "--by is required";
  EXPECT_EQ(dpiflow({"tradeoff", "impactt", "-w", wa, "--by", "dt_s", "--responses", "fpf_loaded"}).code, 2);
}

TEST(CliRun, PlanExplainsWhyATaskRuns) {
  ScratchDir d;
  auto wf = d.file("wf.yaml", R"(campaign: p
store: p.sqlite
tasks:
  a:
    stage: noop
    sweep: {x: [1, 2]}
)");
  auto p0 = dpiflow({"plan", wf});
  ASSERT_EQ(p0.code, 0) << p0.err;
  EXPECT_NE(p0.out.find("2 to run: no cached task of this stage"), std::string::npos) << p0.out;
  ASSERT_EQ(dpiflow({"run", wf, "-q"}).code, 0);
  d.file("wf.yaml", R"(campaign: p
store: p.sqlite
tasks:
  a:
    stage: noop
    sweep: {x: [1, 2, 7]}
)");
  auto p1 = dpiflow({"plan", wf, "--verbose"});
  ASSERT_EQ(p1.code, 0) << p1.err;
  EXPECT_NE(p1.out.find("1 to run: parameters differ in x"), std::string::npos) << p1.out;
  EXPECT_NE(p1.out.find("-> 7"), std::string::npos) << p1.out;
  EXPECT_NE(p1.out.find("median"), std::string::npos) << "estimate from earlier attempts:\n" << p1.out;
  auto dry = dpiflow({"run", wf, "--dry-run"});
  EXPECT_EQ(dry.code, 0);
  EXPECT_NE(dry.out.find("parameters differ in x"), std::string::npos);
  auto p2 = dpiflow({"plan", wf, "--rerun", "a"});
  EXPECT_NE(p2.out.find("forced by --rerun"), std::string::npos) << p2.out;
}

TEST(CliRun, FailedTaskGivesExitOneAndSkipsDependents) {
  ScratchDir d;
  auto wf = d.file("wf.yaml", R"(campaign: f
store: f.sqlite
tasks:
  a:
    stage: noop
    sweep: {x: [1, 2], crash: [false, true]}
  b:
    stage: noop
    needs: a
)");
  auto r = dpiflow({"run", wf, "-j", "2"});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("SIGABRT"), std::string::npos) << r.out;
  // 4 a tasks (2 crash), 4 b tasks (2 skipped).
  auto st =
      dpiflow({"sql", "--store", d.path + "/f.sqlite",
               "SELECT status, count(*) FROM attempt GROUP BY status ORDER BY status", "--format", "csv"});
  EXPECT_EQ(st.code, 0) << st.err;
  EXPECT_NE(st.out.find("failed,2"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("ok,4"), std::string::npos) << st.out;
}

TEST(CliRun, SigintStopsCleanlyWithExit130AndTheRunResumes) {
  ScratchDir d;
  auto wf = d.file("wf.yaml", R"(campaign: s
store: s.sqlite
tasks:
  quick:
    stage: noop
    sweep: {x: [1, 2]}
  slow:
    stage: noop
    needs: quick
    params: {sleep: 30 s}
)");
  Background bg({"run", wf, "-j", "2"}, "", d.path);
  // Wait (no fixed sleep: under a sanitizer on a loaded machine the quick tasks can take seconds) until both
  // quick tasks are stored and both slow ones have begun their attempts (30 s each: still running then).
  ASSERT_TRUE(wait_for_attempts(d.path + "/s.sqlite", "ok", 2, 120)) << slurp_file(bg.err);
  ASSERT_TRUE(wait_for_attempts(d.path + "/s.sqlite", "running", 2, 120)) << slurp_file(bg.err);
  ASSERT_TRUE(bg.running()) << slurp_file(bg.err);
  auto t0 = std::chrono::steady_clock::now();
  ::kill(bg.pid, SIGINT);  // once
  int code = bg.wait(25);
  // Well before the slow tasks' 30 s: the run cancelled them rather than waiting.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
  EXPECT_EQ(code, 130) << slurp_file(bg.err);
  auto st =
      dpiflow({"sql", "--store", d.path + "/s.sqlite",
               "SELECT status, count(*) FROM attempt GROUP BY status ORDER BY status", "--format", "csv"});
  EXPECT_NE(st.out.find("cancelled,2"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("ok,2"), std::string::npos) << st.out;
  EXPECT_EQ(st.out.find("running"), std::string::npos) << st.out;
  // Nothing of ours is left running: no process has the spool open.
  auto plan = dpiflow({"plan", wf});
  EXPECT_NE(plan.out.find("2 to run"), std::string::npos) << plan.out;
}

// The workers run the coordinator's own code: a worker started after the binary on disk was replaced (here
// the one that takes over after a crash, for the retry) still runs the image the run started with, so no
// part of a run is computed by other code than the stage versions in its keys say.
TEST(CliRun, AReplacementWorkerRunsTheCoordinatorsBinaryNotTheFileOnDisk) {
  ScratchDir d;
  const std::string exe = d.path + "/dpiflow";
  std::filesystem::copy_file(DPIFLOW_BIN, exe);
  auto wf = d.file("wf.yaml", R"(campaign: r
store: r.sqlite
tasks:
  crash:
    stage: noop
    params: {crash: true, sleep: 1 s}
    retries: 1
)");
  Background bg({"run", wf, "-j", "1"}, "", d.path, exe);
  wait_for_attempts(d.path + "/r.sqlite", "running", 1);  // the first attempt runs in the first worker
  // replace the binary (a new file renamed over it, as a rebuild does) by a script that leaves a mark
  const std::string marker = d.path + "/replacement-ran";
  {
    std::ofstream(exe + ".new") << "#!/bin/sh\ntouch " << marker << "\nexit 3\n";
    std::filesystem::permissions(exe + ".new", std::filesystem::perms::owner_all);
    std::filesystem::rename(exe + ".new", exe);
  }
  EXPECT_EQ(bg.wait(60), 1) << slurp_file(bg.err);  // the task failed (it crashes, twice)
  EXPECT_FALSE(std::filesystem::exists(marker)) << "a worker ran the replaced file";
  auto st = dpiflow({"sql", "--store", d.path + "/r.sqlite",
                     "SELECT count(*) FROM attempt WHERE error LIKE '%abort%' OR error LIKE '%signal 6%' "
                     "OR error LIKE '%SIGABRT%'",
                     "--format", "csv"});
  EXPECT_NE(st.out.find("\n2"), std::string::npos) << st.out;  // both attempts crashed in noop's abort()
}

TEST(CliRun, CommandDemoWorkflowRuns) {
  ScratchDir d;
  std::filesystem::create_directories(d.path + "/workflows/examples");
  for (const char* f : {"command-demo.yaml", "command-demo.sh"})
    std::filesystem::copy_file(std::string(DPIFLOW_SOURCE_DIR) + "/workflows/examples/" + f,
                               d.path + "/workflows/examples/" + f);
  auto r = dpiflow({"run", "workflows/examples/command-demo.yaml", "-j", "2"}, d.path);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  auto q = dpiflow({"sql", "--store", d.path + "/results/command-demo.sqlite",
                    "SELECT json_extract(result, '$.total') FROM result WHERE json_extract(result, "
                    "'$.total') IS NOT NULL",
                    "--format", "csv"},
                   d.path);
  ASSERT_EQ(q.code, 0) << q.err;
  EXPECT_NE(q.out.find("55"), std::string::npos) << "1+4+9+16+25:\n" << q.out;
}

}  // namespace
}  // namespace dpiflow::testing
