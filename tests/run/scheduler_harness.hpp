// The scheduler on an in-memory store with a real worker pool (the test binary's `dpiflow`) and the inline
// executor: what tests/run's scheduler tests drive.
#pragma once
#include "engine/run/inline_executor.hpp"
#include "engine/run/local_executor.hpp"
#include "engine/run/scheduler.hpp"
#include "fake_store.hpp"
#include "run_test_util.hpp"

namespace dpiflow::testing {

struct Harness {
  ScratchDir dir;
  FakeStore store{dir.path + "/spool"};
  run::SchedulerOptions opt;
  Harness() {
    opt.jobs = 2;
    opt.progress = run::ProgressMode::Quiet;
    opt.host = "testhost";
  }
  run::RunSummary run(const Workflow& wf) {
    run::LocalExecutor local(run::LocalExecutorOptions{opt.jobs, store.spool_dir(), DPIFLOW_BIN, "", {}});
    run::InlineExecutor inl;
    run::Scheduler s(wf, stages(), store, {{"local", &local}, {"inline", &inl}}, opt);
    return s.run();
  }
  double sum(const std::string& key) { return store.results.at(key).result.at("sum").get<double>(); }
};

}  // namespace dpiflow::testing
