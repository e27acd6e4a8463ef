// `dpiflow run WF.yaml [-j N] [--rerun STAGE]... [--dry-run]`: run what is not cached yet (docs/running.md).
#include <unistd.h>

#include <filesystem>
#include <iostream>

#include <spdlog/spdlog.h>

#include "engine/cli/run_options.hpp"
#include "engine/run/inline_executor.hpp"
#include "engine/run/local_executor.hpp"
#include "engine/run/network_fs.hpp"
#include "engine/run/scheduler.hpp"
#include "engine/run/signals.hpp"
#include "engine/run/slurm_executor.hpp"
#include "engine/run/sqlite_run_store.hpp"
#include "store/store.hpp"

namespace dpiflow::cli {
namespace {

std::string self_exe() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? "/proc/self/exe" : p.string();
}

bool uses(const Workflow& wf, const std::string& executor) {
  for (const auto& t : wf.tasks)
    if (t.policy.executor == executor) return true;
  return false;
}

int run_workflow(const RunOptions& o, AppContext& ctx) {
  Workflow wf = load_workflow(o.workflow, ctx.registry);
  if (!o.executor.empty())
    for (auto& t : wf.tasks)
      if (t.policy.executor != "inline") t.policy.executor = o.executor;
  if (o.dry_run) return print_plan(o, wf, ctx);
  if (auto fs = run::network_file_system(wf.store_path); fs && !o.allow_network_store) {
    std::cerr
        << "dpiflow: error: the store " << wf.store_path << " is on a network file system (" << *fs
        << "), where SQLite's locking is unreliable; keep the store on a local disk (the Slurm spool may "
           "stay on the shared one: docs/running.md), or pass --allow-network-store\n";
    return kStoreUnusable;
  }
  run::SchedulerOptions so;
  so.jobs = jobs_or_cores(o.jobs);
  so.rerun = checked_rerun(o, wf, ctx.registry);
  so.progress = ctx.quiet ? run::ProgressMode::Quiet : run::ProgressMode::Auto;

  // Before anything is created: a run that needs Slurm where none answers stops here.
  std::string slurm_why;
  const bool to_slurm = uses(wf, "slurm");
  bool slurm_ok = to_slurm && run::SlurmClient{}.available(&slurm_why);
  if (to_slurm && !slurm_ok) {
    std::cerr << "dpiflow: error: tasks of " << wf.file << " go to Slurm, but " << slurm_why << "\n";
    return kNoExecutor;
  }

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
  std::map<std::string, run::Executor*> executors{{"local", &local}, {"inline", &inl}};
  // Slurm: for the tasks that go there, and to adopt the jobs an earlier run left in the queue.
  std::unique_ptr<run::SlurmExecutor> slurm;
  bool left_in_slurm = false;
  for (const auto& a : st->running_attempts()) left_in_slurm = left_in_slurm || a.executor == "slurm";
  if (left_in_slurm && !to_slurm) slurm_ok = run::SlurmClient{}.available(&slurm_why);
  if (slurm_ok) {
    run::SlurmExecutorOptions so_slurm;
    so_slurm.spool = st->spool_dir();
    so_slurm.exe = self_exe();
    so_slurm.extra_args = {"--log-level", ctx.log_level};
    so_slurm.detach = o.detach;
    slurm = std::make_unique<run::SlurmExecutor>(so_slurm);
    executors["slurm"] = slurm.get();
  } else if (left_in_slurm) {
    spdlog::warn("the store has attempts of an earlier run on Slurm, but {}: they are closed as lost",
                 slurm_why);
  }
  if (!ctx.quiet)
    spdlog::info("campaign {}: {} tasks, store {}, -j {}{}", wf.campaign, wf.tasks.size(), wf.store_path,
                 so.jobs, slurm ? ", Slurm" : "");
  run::Scheduler scheduler(wf, ctx.registry, rs, executors, so);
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
  sub->add_option("--executor", o->executor,
                  "run every task (except `inline` ones) there, whatever the workflow says")
      ->check(CLI::IsMember({"local", "slurm"}));
  sub->add_flag(
      "--detach", o->detach,
      "on Ctrl-C leave the Slurm jobs running (a later `run` adopts them) instead of cancelling them");
  sub->add_flag("--allow-network-store", o->allow_network_store,
                "use a store on a network file system although SQLite's locking is unreliable there");
  return std::function<int()>([&ctx, o]() { return run_workflow(*o, ctx); });
});

}  // namespace
}  // namespace dpiflow::cli
