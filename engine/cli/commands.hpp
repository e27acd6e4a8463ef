// The command table of the `dpiflow` tool. Each command lives in its own file cmd_<name>.cpp and registers
// itself with a static CommandRegistrar, so adding a command touches no other file.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "engine/core/registry.hpp"

namespace dpiflow::cli {

// Shared by every command: the stage table and the global options.
struct AppContext {
  StageRegistry registry;
  std::string log_level = "info";
  bool quiet = false;
};

// Exit codes (documented in docs/cli.md).
enum ExitCode : int {
  kOk = 0,
  kTaskFailures = 1,   // the run finished, but some tasks failed or were skipped
  kBadInput = 2,       // invalid workflow, parameters, query or file: nothing ran
  kStoreBusy = 3,      // another coordinator holds the store
  kStoreUnusable = 4,  // the store or the file system cannot be used (store::StoreUnusable)
  kNoExecutor = 5,     // an executor the run needs does not answer (no Slurm controller): nothing ran
  kInterrupted = 130,  // SIGINT/SIGTERM: stopped cleanly, resumable
  kInternal = 70,      // a bug: please report
};

// `setup` adds the subcommand with its options to `app` and returns the function that runs it (returns the
// exit code).
using CommandSetup = std::function<std::function<int()>(CLI::App& app, AppContext& ctx)>;

struct CommandEntry {
  std::string name;
  int order;  // position in --help
  CommandSetup setup;
};

std::vector<CommandEntry>& command_table();

struct CommandRegistrar {
  CommandRegistrar(std::string name, int order, CommandSetup setup) {
    command_table().push_back({std::move(name), order, std::move(setup)});
  }
};

}  // namespace dpiflow::cli
