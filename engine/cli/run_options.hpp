// Options shared by `dpiflow run` and `dpiflow plan` (cmd_run.cpp, cmd_plan.cpp).
#pragma once
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "engine/cli/commands.hpp"
#include "engine/workflow.hpp"

namespace dpiflow::cli {

struct RunOptions {
  std::string workflow;
  int jobs = 0;  // 0 = number of cores
  std::vector<std::string> rerun;
  bool dry_run = false;
  bool verbose = false;
  std::string executor;  // "" = as the workflow says; else every task not `inline` goes there
  bool detach = false;   // on SIGINT/SIGTERM leave Slurm jobs running for a later run to adopt
  bool allow_network_store = false;
};

// The --rerun names, checked against the workflow's task and stage names (InputError with a hint otherwise).
std::set<std::string> checked_rerun(const RunOptions& o, const Workflow& wf, const StageRegistry& registry);
std::size_t jobs_or_cores(int jobs);
// `dpiflow plan` body, also used by `run --dry-run`.
int print_plan(const RunOptions& o, const Workflow& wf, AppContext& ctx);

}  // namespace dpiflow::cli
