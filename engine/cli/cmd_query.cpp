// `dpiflow query VIEW`: filter a view of the store (column names validated, values bound).
#include <iostream>

#include "engine/cli/commands.hpp"
#include "engine/cli/store_option.hpp"
#include "store/query.hpp"

namespace dpiflow::cli {
namespace {

struct QueryOptions {
  std::string view;
  std::vector<std::string> where, columns, order;
  std::int64_t limit = -1;  // no --limit (a given one is checked: 0 or more)
  double timeout_s = kDefaultTimeoutS;
  std::string campaign;
  bool all_campaigns = false;
  std::string format = "table";
};

CommandRegistrar reg("query", 50, [](CLI::App& app, AppContext&) {
  auto* sub = app.add_subcommand("query", "Filter a view of the store (without VIEW: list the views)");
  auto o = std::make_shared<QueryOptions>();
  auto store = add_store_option(sub);
  sub->add_option("view", o->view, "view name (impact, fragment, collision, ...)");
  sub->add_option("--where", o->where, "COLUMN OP VALUE, OP one of = != < <= > >= ~ (LIKE); repeat to AND");
  sub->add_option("--columns", o->columns, "columns to show, comma-separated (default: all)")->delimiter(',');
  sub->add_option("--order", o->order, "order by COLUMN [desc], comma-separated")->delimiter(',');
  sub->add_option("--limit", o->limit, "at most N rows")->check(non_negative("the number of rows to show"));
  add_campaign_options(sub, o->campaign, o->all_campaigns);
  sub->add_option("--format", o->format, "table, csv or json")->capture_default_str();
  add_timeout_option(sub, o->timeout_s);
  sub->footer(
      "Example: dpiflow query impact -w workflows/paper.yaml --where 'velocity_m_s >= 10' "
      "--columns key,velocity_m_s,fpf_loaded --order 'velocity_m_s desc' --limit 5");
  return std::function<int()>([o, store]() {
    return run_store_command([&]() {
      const auto fmt = store::parse_format(o->format);
      store::Reader reader(resolve_store_path(*store));
      reader.set_time_limit(o->timeout_s, timeout_hint());
      if (o->view.empty()) {
        store::Table t;
        t.columns = {"view", "columns"};
        for (const auto& v : reader.views()) {
          std::string cols;
          for (const auto& c : reader.columns_of(v)) cols += (cols.empty() ? "" : ",") + c;
          t.rows.push_back({Json(v), Json(cols)});
        }
        store::write_table(t, fmt, std::cout);
        return int(kOk);
      }
      store::ViewQuery q;
      q.view = o->view;
      q.where = o->where;
      q.columns = o->columns;
      q.order = o->order;
      if (o->limit >= 0) q.limit = o->limit;
      q.campaign = scoped_campaign(*store, o->campaign, o->all_campaigns);
      // Streamed: csv and json rows go out as SQLite returns them (memory does not grow with the rows).
      store::TableWriter out(fmt, std::cout);
      reader.query(q, out);
      out.finish();
      return int(kOk);
    });
  });
});

}  // namespace
}  // namespace dpiflow::cli
