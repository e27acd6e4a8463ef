// `dpiflow run WF.yaml [-j N] [--rerun STAGE]... [--dry-run]`: run what is not cached yet (docs/running.md).
#include <unistd.h>

#include <filesystem>
#include <iostream>

#include <spdlog/spdlog.h>

#include "engine/cli/run_options.hpp"
#include "engine/run/inline_executor.hpp"
#include "engine/run/local_executor.hpp"
#include "engine/run/scheduler.hpp"
#include "engine/run/signals.hpp"
#include "engine/run/sqlite_run_store.hpp"
#include "store/store.hpp"

namespace dpiflow::cli {
namespace {

std::string self_exe() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? "/proc/self/exe" : p.string();
}

int run_workflow(const RunOptions& o, AppContext& ctx) {
  Workflow wf = load_workflow(o.workflow, ctx.registry);
  if (o.dry_run) return print_plan(o, wf, ctx);
  run::SchedulerOptions so;
  so.jobs = jobs_or_cores(o.jobs);
  so.rerun = checked_rerun(o, wf, ctx.registry);
  so.progress = ctx.quiet ? run::ProgressMode::Quiet : run::ProgressMode::Auto;

  // Store::open checks the file before it creates anything (its directory, the lock, -wal, -shm).
  std::unique_ptr<store::Store> st;
  try {
    st = store::Store::open(wf.store_path, store::Store::Mode::Coordinator, &ctx.registry);
  } catch (const store::StoreBusy& e) {
    std::cerr << "dpiflow: error: " << e.what() << "\n";
    return kStoreBusy;
  }
  st->register_campaign(wf);

  run::install_stop_handlers();
  run::SqliteRunStore rs(*st);
  // the workers exec /proc/self/exe, this process's own image: a binary rebuilt during the run does not
  // get to compute part of it
  run::LocalExecutor local(run::LocalExecutorOptions{
      so.jobs, st->spool_dir(), "/proc/self/exe", self_exe(), {"--log-level", ctx.log_level}});
  run::InlineExecutor inl;
  if (!ctx.quiet)
    spdlog::info("campaign {}: {} tasks, store {}, -j {}", wf.campaign, wf.tasks.size(), wf.store_path,
                 so.jobs);
  run::Scheduler scheduler(wf, ctx.registry, rs, {{"local", &local}, {"inline", &inl}}, so);
  run::RunSummary summary = scheduler.run();
  std::cout << "campaign " << wf.campaign << ":\n" << summary.format() << "\n";
  std::cout.flush();
  return summary.exit_code();
}

CommandRegistrar reg("run", 10, [](CLI::App& app, AppContext& ctx) {
  auto* sub = app.add_subcommand("run", "Run a workflow: every task not cached yet (resumes a killed run)");
  auto o = std::make_shared<RunOptions>();
  sub->add_option("workflow", o->workflow, "workflow file (YAML)")->required()->check(CLI::ExistingFile);
  sub->add_option("-j,--jobs", o->jobs, "tasks run in parallel (default: number of cores)")
      ->check(CLI::Range(1, 4096));
  sub->add_option("--rerun", o->rerun,
                  "recompute this stage's (or task's) tasks although cached, and their "
                  "dependents; repeatable");
  sub->add_flag("--dry-run", o->dry_run, "print the plan (as `dpiflow plan`) and run nothing");
  sub->add_flag("-v,--verbose", o->verbose, "with --dry-run: one line per task");
  return std::function<int()>([&ctx, o]() { return run_workflow(*o, ctx); });
});

}  // namespace
}  // namespace dpiflow::cli
