// `dpiflow sql "SELECT ..."`: one read-only SQL statement against the store.
#include <iostream>

#include "engine/cli/commands.hpp"
#include "engine/cli/store_option.hpp"
#include "store/query.hpp"

namespace dpiflow::cli {
namespace {

CommandRegistrar reg("sql", 51, [](CLI::App& app, AppContext&) {
  auto* sub =
      app.add_subcommand("sql", "Run one read-only SQL statement (writes, ATTACH, pragma changes refused)");
  auto text = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("table");
  auto timeout = std::make_shared<double>(kDefaultTimeoutS);
  auto store = add_store_option(sub);
  sub->add_option("statement", *text, "the SQL statement")->required();
  sub->add_option("--format", *format, "table, csv or json")->capture_default_str();
  add_timeout_option(sub, *timeout);
  sub->footer(
      "Example: dpiflow sql --store results/paper.sqlite \"SELECT stage, count(*) FROM task GROUP BY "
      "stage\"");
  return std::function<int()>([text, format, timeout, store]() {
    return run_store_command([&]() {
      const auto fmt = store::parse_format(*format);
      store::Reader reader(resolve_store_path(*store));
      reader.set_time_limit(*timeout, timeout_hint());
      store::TableWriter out(fmt, std::cout);  // streamed (csv, json)
      reader.sql(*text, out);
      out.finish();
      return int(kOk);
    });
  });
});

}  // namespace
}  // namespace dpiflow::cli
