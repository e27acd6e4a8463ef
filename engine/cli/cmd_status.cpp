// `dpiflow status [CAMPAIGN]`: per stage done / cached / running / failed / pending (a read-only open: works
// during a run). The definitions are in docs/cli.md.
#include <iostream>

#include "engine/cli/commands.hpp"
#include "engine/cli/store_option.hpp"
#include "engine/core/registry.hpp"
#include "store/lock.hpp"
#include "store/query.hpp"
#include "store/store.hpp"

namespace dpiflow::cli {
namespace {

CommandRegistrar reg("status", 40, [](CLI::App& app, AppContext&) {
  auto* sub = app.add_subcommand(
      "status", "Per stage: done, cached, running, failed and pending tasks (works during a run)");
  auto campaign = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("table");
  auto store = add_store_option(sub);
  auto all = std::make_shared<bool>(false);
  auto* camp = sub->add_option("campaign", *campaign,
                               "one campaign (default: with -w the workflow's, with --store every campaign)");
  sub->add_flag("--all-campaigns", *all, "every campaign in the store")->excludes(camp);
  sub->add_option("--format", *format, "table, csv or json")->capture_default_str();
  return std::function<int()>([campaign, all, format, store]() {
    return run_store_command([&]() {
      const auto fmt = store::parse_format(*format);
      const auto path = resolve_store_path(*store);
      const std::string name = scoped_campaign(*store, *campaign, *all);
      {
        store::Reader reader(path);
        auto known = reader.sql("SELECT name FROM campaign ORDER BY name");
        std::vector<std::string> names;
        for (auto& r : known.rows) names.push_back(r[0].get<std::string>());
        if (!name.empty() && std::find(names.begin(), names.end(), name) == names.end()) {
          std::string msg = "unknown campaign '" + name + "'";
          auto hint = nearest(name, names);
          if (!hint.empty()) msg += " (did you mean '" + hint + "'?)";
          throw store::QueryError(msg);
        }
      }
      auto s = store::Store::open(path, store::Store::Mode::ReadOnly);
      store::Table t;
      t.columns = {"stage", "total", "done", "cached", "running", "failed", "pending"};
      int tot[6] = {0, 0, 0, 0, 0, 0};
      for (const auto& c : s->status(name)) {
        const int v[6] = {c.total, c.done, c.cached, c.running, c.failed, c.pending};
        std::vector<Json> row{Json(c.stage)};
        for (int i = 0; i < 6; ++i) {
          row.push_back(Json(v[i]));
          tot[i] += v[i];
        }
        t.rows.push_back(std::move(row));
      }
      if (fmt == store::Format::Table) {
        std::vector<Json> row{Json("(all)")};
        for (int v : tot) row.push_back(Json(v));
        t.rows.push_back(std::move(row));
        auto holder = store::CoordinatorLock::holder(path + ".lock");
        std::cout << "store " << path << (name.empty() ? "" : ", campaign " + name) << "\n";
        if (!holder.empty()) std::cout << "running: " << holder << "\n";
      }
      store::write_table(t, fmt, std::cout);
      return int(kOk);
    });
  });
});

}  // namespace
}  // namespace dpiflow::cli
