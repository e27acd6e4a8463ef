// `dpiflow plan WF.yaml`: what a run would do, without running anything (also `run --dry-run`).
#include <filesystem>
#include <iostream>
#include <string_view>
#include <thread>
#include <unordered_set>

#include "engine/cli/run_options.hpp"
#include "engine/run/plan.hpp"
#include "engine/run/store_plan_source.hpp"

namespace dpiflow::cli {

std::size_t jobs_or_cores(int jobs) {
  if (jobs > 0) return std::size_t(jobs);
  return std::max(1u, std::thread::hardware_concurrency());
}

std::set<std::string> checked_rerun(const RunOptions& o, const Workflow& wf, const StageRegistry& registry) {
  std::set<std::string> names;
  // The distinct task and stage names (a handful), without sorting two strings per task.
  std::vector<std::string> known;
  {
    std::unordered_set<std::string_view> seen;
    for (const auto& t : wf.tasks)
      for (const std::string* s : {&t.name, &t.stage})
        if (seen.insert(*s).second) known.push_back(*s);
  }
  std::sort(known.begin(), known.end());
  std::vector<Diagnostic> problems;
  for (const auto& r : o.rerun) {
    if (std::binary_search(known.begin(), known.end(), r)) {
      names.insert(r);
      continue;
    }
    std::string msg = "'" + r + "' is neither a task nor a stage of this workflow";
    auto hint = nearest(r, known);
    if (hint.empty() && registry.find(r)) msg += " (stage " + r + " is not used here)";
    if (!hint.empty()) msg += " (did you mean '" + hint + "'?)";
    problems.push_back(Diagnostic{"", 0, 0, "--rerun", msg});
  }
  if (!problems.empty()) throw InputError(problems);
  return names;
}

int print_plan(const RunOptions& o, const Workflow& wf, AppContext& ctx) {
  std::unique_ptr<store::Store> st;
  std::error_code ec;
  if (std::filesystem::exists(wf.store_path, ec)) {
    try {
      st = store::Store::open(wf.store_path, store::Store::Mode::ReadOnly, &ctx.registry);
    } catch (const store::StoreUnusable&) {
      throw;  // exit code 4 (main.cpp)
    } catch (const store::StoreError& e) {
      std::cerr << "dpiflow: error: " << e.what() << "\n";
      return kBadInput;
    }
  }
  run::StorePlanSource src(st.get());
  run::PlanOptions po;
  po.jobs = jobs_or_cores(o.jobs);
  po.rerun = checked_rerun(o, wf, ctx.registry);
  po.verbose = o.verbose;
  run::Plan plan = run::make_plan(wf, src, po);
  std::cout << "plan for campaign " << wf.campaign << " (store " << wf.store_path
            << (st ? "" : ", not created yet") << ", -j " << po.jobs << ")\n"
            << plan.format(o.verbose);
  return kOk;
}

namespace {

CommandRegistrar reg("plan", 20, [](CLI::App& app, AppContext& ctx) {
  auto* sub = app.add_subcommand(
      "plan", "Dry run: per task, cached or to run and why, and a cost estimate from earlier attempts");
  auto o = std::make_shared<RunOptions>();
  sub->add_option("workflow", o->workflow, "workflow file (YAML)")->required()->check(CLI::ExistingFile);
  sub->add_option("-j,--jobs", o->jobs, "tasks run in parallel, for the estimate (default: number of cores)")
      ->check(CLI::Range(1, 4096));
  sub->add_option("--rerun", o->rerun, "as `run --rerun`: count this stage's (or task's) tasks as to run");
  sub->add_flag("-v,--verbose", o->verbose, "one line per task with its key and why it runs");
  return std::function<int()>([&ctx, o]() {
    Workflow wf = load_workflow(o->workflow, ctx.registry);
    return print_plan(*o, wf, ctx);
  });
});

}  // namespace
}  // namespace dpiflow::cli
