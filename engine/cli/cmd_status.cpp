// `dpiflow status [CAMPAIGN]`: per stage done / cached / running / failed / pending (a read-only open: works
// during a run). The definitions are in docs/cli.md.
#include <iostream>
#include <map>
#include <optional>
#include <set>

#include "engine/cli/commands.hpp"
#include "engine/cli/store_option.hpp"
#include "engine/core/registry.hpp"
#include "engine/run/slurm_client.hpp"
#include "store/lock.hpp"
#include "store/query.hpp"
#include "store/store.hpp"

namespace dpiflow::cli {
namespace {

// The campaign's attempts on Slurm, per stage: queued / running in the cluster, or ended and not yet
// ingested by the coordinator; with their array ids.
void print_slurm_jobs(store::Reader& reader, const std::string& campaign) {
  std::string q =
      "SELECT task.stage, attempt.job_id FROM attempt JOIN task USING (key) WHERE attempt.status = 'running' "
      "AND attempt.executor = 'slurm' AND attempt.job_id != ''";
  if (!campaign.empty()) {
    std::string quoted = "'";
    for (char c : campaign) quoted += c == '\'' ? std::string("''") : std::string(1, c);
    q += " AND attempt.key IN (SELECT key FROM campaign_task WHERE campaign = " + quoted + "')";
  }
  auto rows = reader.sql(q + " ORDER BY task.stage, attempt.id").rows;
  if (rows.empty()) return;
  std::set<std::string> arrays;
  for (const auto& r : rows)
    if (auto e = run::split_element_id(r[1].get<std::string>())) arrays.insert(e->first);
  run::SlurmClient client;
  client.timeout_s = 20;
  std::optional<std::map<std::string, run::SlurmQueueEntry>> queue;
  if (client.available()) queue = client.queue({arrays.begin(), arrays.end()});
  struct Counts {
    int queued = 0, running = 0, ended = 0, unknown = 0;
    std::set<std::string> arrays;
  };
  std::map<std::string, Counts> by_stage;
  for (const auto& r : rows) {
    const auto id = r[1].get<std::string>();
    auto& c = by_stage[r[0].get<std::string>()];
    if (auto e = run::split_element_id(id)) c.arrays.insert(e->first);
    if (!queue) {
      ++c.unknown;
      continue;
    }
    auto it = queue->find(id);
    if (it == queue->end())
      ++c.ended;
    else if (it->second.state == "PENDING" || it->second.state == "CONFIGURING")
      ++c.queued;
    else
      ++c.running;
  }
  std::cout << "\nslurm jobs" << (queue ? "" : " (no Slurm controller answers: states unknown)") << ":\n";
  store::Table t;
  t.columns = {"stage", "queued", "running", "ended", "job arrays"};
  for (const auto& [stage, c] : by_stage) {
    std::string ids;
    for (const auto& a : c.arrays) ids += (ids.empty() ? "" : " ") + a;
    t.rows.push_back({Json(stage), queue ? Json(c.queued) : Json("?"), queue ? Json(c.running) : Json("?"),
                      queue ? Json(c.ended) : Json("?"), Json(ids)});
  }
  store::write_table(t, store::Format::Table, std::cout);
}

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
      if (fmt == store::Format::Table) {
        store::Reader reader(path);
        print_slurm_jobs(reader, name);
      }
      return int(kOk);
    });
  });
});

}  // namespace
}  // namespace dpiflow::cli
