// `dpiflow show KEY`: the provenance of one task (a unique key prefix is enough).
#include <cmath>
#include <ctime>
#include <iostream>

#include "engine/cli/commands.hpp"
#include "engine/cli/store_option.hpp"
#include "engine/run/partial_inputs.hpp"
#include "store/query.hpp"

namespace dpiflow::cli {
namespace {

std::string when(const Json& unix_s) {
  if (!unix_s.is_number()) return "-";
  std::time_t t = std::time_t(std::floor(unix_s.get<double>()));
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

std::string num(const Json& v, const char* unit) {
  if (!v.is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g %s", v.get<double>(), unit);
  return buf;
}

// "    partial: computed from 8 of 9 inputs, ...\n" for a partial result, else "".
std::string partial_line(const Json& d) {
  if (!d.contains("result_inputs") || d["result_inputs"].is_null()) return "";
  return "    partial: " + run::describe_partial(d["result_inputs"].dump()) +
         "; the next run recomputes it once its inputs are complete\n";
}

std::string indent(const std::string& text, const std::string& pad) {
  std::string out;
  for (char c : text) {
    out += c;
    if (c == '\n') out += pad;
  }
  return out;
}

void print(const Json& d) {
  auto& o = std::cout;
  o << "task " << d["key"].get<std::string>() << "\n";
  o << "  stage       " << d["stage"].get<std::string>() << " (version " << d["version"].get<std::string>()
    << ")\n";
  o << "  registered  " << when(d["created"]) << "\n";
  o << "  campaigns  ";
  if (d["campaigns"].empty()) o << " (none: collectable by gc unless a referenced task needs it)";
  o << "\n";
  for (const auto& c : d["campaigns"])
    o << "    " << c["campaign"].get<std::string>() << " as " << c["name"].get<std::string>() << "  "
      << c["labels"].dump() << "\n";
  o << "  params\n    " << indent(d["params"].dump(2), "    ") << "\n";
  o << "  upstream" << (d["upstream"].empty() ? "    (none)" : "") << "\n";
  for (const auto& u : d["upstream"])
    o << "    [" << u["ordinal"] << "] " << u["name"].get<std::string>() << "  "
      << u["key"].get<std::string>() << "  ("
      << (u["stage"].is_string() ? u["stage"].get<std::string>() : "?") << ", "
      << (u["done"].get<bool>() ? "done" : "no result") << ")\n";
  o << "  downstream" << (d["downstream"].empty() ? "  (none)" : "") << "\n";
  for (const auto& u : d["downstream"])
    o << "    " << u["key"].get<std::string>() << "  (" << u["stage"].get<std::string>() << ")\n";
  o << "  attempts" << (d["attempts"].empty() ? "    (none)" : "") << "\n";
  for (const auto& a : d["attempts"]) {
    o << "    #" << a["id"] << " " << a["status"].get<std::string>() << "  "
      << a["executor"].get<std::string>() << " on " << a["host"].get<std::string>();
    if (!a["job_id"].get<std::string>().empty()) o << " job " << a["job_id"].get<std::string>();
    o << "\n      start " << when(a["start"]) << "  end " << when(a["end"]) << "\n      wall "
      << num(a["wall_s"], "s") << "  cpu " << num(a["cpu_s"], "s") << "  peak rss "
      << num(a["peak_rss_mb"], "MB") << "\n      dpiflow " << a["dpiflow_version"].get<std::string>()
      << "  stage version " << a["stage_version"].get<std::string>() << "\n";
    if (!a["error"].get<std::string>().empty())
      o << "      error: " << indent(a["error"].get<std::string>(), "        ") << "\n";
    for (const auto& w : a["warnings"]) o << "      warning: " << w.get<std::string>() << "\n";
  }
  o << "  result";
  if (d["result"].is_null())
    o << "      (none)\n";
  else
    o << "      (attempt #" << d["result_attempt"] << ", " << when(d["result_created"]) << ")\n"
      << partial_line(d) << "    " << indent(d["result"].dump(2), "    ") << "\n";
  o << "  rows" << (d["rows"].empty() ? "        (no typed tables)" : "") << "\n";
  for (const auto& [t, n] : d["rows"].items()) o << "    " << t << ": " << n << "\n";
  o << "  artefacts";
  if (d["artefacts"].is_null()) {
    o << "   (none)\n";
  } else {
    o << "   " << d["artefacts"]["dir"].get<std::string>() << "\n";
    for (const auto& f : d["artefacts"]["files"])
      o << "    " << f["path"].get<std::string>() << "  " << f["bytes"] << " bytes\n";
  }
}

CommandRegistrar reg("show", 52, [](CLI::App& app, AppContext&) {
  auto* sub = app.add_subcommand(
      "show", "Provenance of one task: params, upstream, attempts, result, rows, artefacts");
  auto key = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto store = add_store_option(sub);
  sub->add_option("key", *key, "task key or a unique prefix of it")->required();
  sub->add_flag("--json", *json, "print the provenance as one JSON document");
  return std::function<int()>([key, json, store]() {
    return run_store_command([&]() {
      store::Reader reader(resolve_store_path(*store));
      auto doc = reader.show(*key);
      if (*json)
        std::cout << doc.dump(2) << "\n";
      else
        print(doc);
      return int(kOk);
    });
  });
});

}  // namespace
}  // namespace dpiflow::cli
