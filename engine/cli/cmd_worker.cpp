// `dpiflow worker --in-fd N --out-fd M`: the long-lived child process of the local executor (hidden from
// --help). It reads "run <input.json>" lines, runs each task and answers "done <result.json>"
// (docs/running.md).
#include "engine/cli/commands.hpp"
#include "engine/run/worker.hpp"

namespace dpiflow::cli {
namespace {

CommandRegistrar reg("worker", 1000, [](CLI::App& app, AppContext& ctx) {
  auto* sub =
      app.add_subcommand("worker", "Run tasks for a coordinator (internal; started by `dpiflow run`)");
  sub->group("");  // hidden
  auto in_fd = std::make_shared<int>(-1);
  auto out_fd = std::make_shared<int>(-1);
  sub->add_option("--in-fd", *in_fd, "file descriptor the coordinator writes requests to")->required();
  sub->add_option("--out-fd", *out_fd, "file descriptor for the replies")->required();
  return std::function<int()>(
      [&ctx, in_fd, out_fd]() { return run::worker_main(*in_fd, *out_fd, ctx.registry); });
});

}  // namespace
}  // namespace dpiflow::cli
