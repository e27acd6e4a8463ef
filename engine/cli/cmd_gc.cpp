// `dpiflow gc [--dry-run]`: delete tasks no campaign references (nor needs upstream), with their results,
// rows, attempts and artefacts. Takes the coordinator lock, so it refuses while a run holds the store.
#include <iostream>

#include "engine/cli/commands.hpp"
#include "engine/cli/store_option.hpp"
#include "store/store.hpp"

namespace dpiflow::cli {
namespace {

CommandRegistrar reg("gc", 80, [](CLI::App& app, AppContext& ctx) {
  auto* sub = app.add_subcommand("gc", "Delete results and artefacts that no campaign references");
  auto dry = std::make_shared<bool>(false);
  auto store = add_store_option(sub);
  sub->add_flag("-n,--dry-run", *dry, "only report what would be deleted");
  return std::function<int()>([&ctx, dry, store]() {
    return run_store_command([&]() {
      const auto path = resolve_store_path(*store);
      std::error_code ec;
      if (!std::filesystem::exists(path, ec)) throw store::StoreError("no store at " + path);
      auto s = store::Store::open(path, store::Store::Mode::Coordinator, &ctx.registry);
      auto r = s->gc(*dry);
      std::cout << (*dry ? "would delete " : "deleted ") << r.keys.size() << " tasks (" << r.results
                << " results, " << r.rows << " typed rows, " << r.attempts << " attempts, " << r.artefacts
                << " artefact dirs, " << r.orphan_dirs << " orphan dirs, " << r.artefact_bytes
                << " bytes of artefacts)\n";
      for (const auto& k : r.keys) std::cout << "  " << k << "\n";
      return int(kOk);
    });
  });
});

}  // namespace
}  // namespace dpiflow::cli
