// dpiflow: run multi-scale DPI simulation campaigns from declarative workflow files.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "engine/cli/commands.hpp"
#include "engine/core/diagnostic.hpp"
#include "engine/core/version.hpp"
#include "engine/run/executor.hpp"
#include "stages/registry.hpp"
#include "store/store.hpp"

namespace dpiflow::cli {
std::vector<CommandEntry>& command_table() {
  static std::vector<CommandEntry> table;
  return table;
}
}  // namespace dpiflow::cli

int main(int argc, char** argv) {
  using namespace dpiflow::cli;
  AppContext ctx;
  dpiflow::register_all_stages(ctx.registry);

  CLI::App app{
      "dpiflow: multi-scale dry powder inhaler campaigns (DEM impact -> surfaces -> inhaler -> dispersion)",
      "dpiflow"};
  app.set_version_flag("--version", std::string(dpiflow::version()));
  app.require_subcommand(1);
  app.fallthrough();  // global options (--quiet, --log-level) may also follow the command
  app.add_option("--log-level", ctx.log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
  app.add_flag("-q,--quiet", ctx.quiet, "only errors and the final summary");

  auto& table = command_table();
  std::sort(table.begin(), table.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  std::vector<std::function<int()>> runners;
  std::vector<CLI::App*> subs;
  for (auto& entry : table) {
    runners.push_back(entry.setup(app, ctx));
    subs.push_back(app.get_subcommand(entry.name));
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kOk : kBadInput;
  }

  auto logger = spdlog::stderr_color_mt("dpiflow");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S] %^%l%$ %v");
  spdlog::set_level(ctx.quiet ? spdlog::level::err : spdlog::level::from_str(ctx.log_level));

  try {
    for (std::size_t i = 0; i < subs.size(); ++i)
      if (subs[i]->parsed()) return runners[i]();
  } catch (const dpiflow::InputError& e) {
    std::cerr << e.what() << "\n";
    return kBadInput;
  } catch (const dpiflow::store::StoreUnusable& e) {  // the user's file or file system, not a bug
    std::cerr << "dpiflow: error: " << e.what() << "\n";
    return kStoreUnusable;
  } catch (const dpiflow::run::ExecutorUnavailable& e) {
    std::cerr << "dpiflow: error: " << e.what() << "\n";
    return kNoExecutor;
  } catch (const dpiflow::store::StoreBusy& e) {
    std::cerr << "dpiflow: error: " << e.what() << "\n";
    return kStoreBusy;
  } catch (const std::exception& e) {
    std::cerr << "dpiflow: error: " << e.what() << "\n";
    return kInternal;
  }
  return kInternal;
}
