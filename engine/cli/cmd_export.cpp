// `dpiflow export VIEW`: a whole view (optionally filtered) as CSV or JSON, written atomically.
#include <iostream>
#include <sstream>

#include "engine/cli/commands.hpp"
#include "engine/cli/store_option.hpp"
#include "store/query.hpp"

namespace dpiflow::cli {
namespace {

struct ExportOptions {
  std::string view, format = "csv", out, campaign;
  bool all_campaigns = false;
  std::vector<std::string> where, order;
};

CommandRegistrar reg("export", 53, [](CLI::App& app, AppContext&) {
  auto* sub =
      app.add_subcommand("export", "Write a view as CSV or JSON (atomically: temporary file + rename)");
  auto o = std::make_shared<ExportOptions>();
  auto store = add_store_option(sub);
  sub->add_option("view", o->view, "view name")->required();
  sub->add_option("--format", o->format, "csv or json")
      ->check(CLI::IsMember({"csv", "json"}))
      ->capture_default_str();
  sub->add_option("--out", o->out, "output file (default: standard output)");
  sub->add_option("--where", o->where, "COLUMN OP VALUE, as for query; repeat to AND");
  sub->add_option("--order", o->order, "order by COLUMN [desc], comma-separated")->delimiter(',');
  add_campaign_options(sub, o->campaign, o->all_campaigns);
  return std::function<int()>([o, store]() {
    return run_store_command([&]() {
      const auto fmt = store::parse_format(o->format);
      store::Reader reader(resolve_store_path(*store));
      store::ViewQuery q;
      q.view = o->view;
      q.where = o->where;
      q.order = o->order;
      q.campaign = scoped_campaign(*store, o->campaign, o->all_campaigns);
      auto t = reader.query(q);
      if (o->out.empty()) {
        store::write_table(t, fmt, std::cout);
      } else {
        std::ostringstream buf;
        store::write_table(t, fmt, buf);
        store::write_file_atomic(o->out, buf.str());
        std::cerr << "wrote " << t.rows.size() << " rows of " << o->view << " to " << o->out << "\n";
      }
      return int(kOk);
    });
  });
});

}  // namespace
}  // namespace dpiflow::cli
