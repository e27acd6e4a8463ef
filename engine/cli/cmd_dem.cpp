// `dpiflow dem SCENE.yaml [--out DIR]`: run one DEM scene (the `dem` stage) outside a workflow. Writes the
// result JSON, the tables as CSV and any VTK snapshots into DIR.
#include <filesystem>
#include <fstream>
#include <iostream>

#include <yaml-cpp/yaml.h>

#include "engine/cli/commands.hpp"
#include "engine/workflow.hpp"
#include "engine/workflow/yaml_load.hpp"

namespace dpiflow::cli {
namespace {

void write_csv(const std::string& path, const Rows& rows) {
  std::ofstream f(path);
  for (std::size_t i = 0; i < rows.columns.size(); ++i) f << (i ? "," : "") << rows.columns[i];
  f << "\n";
  f.precision(12);
  for (const auto& r : rows.data) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (i) f << ",";
      if (r[i].is_string())
        f << r[i].get<std::string>();
      else
        f << r[i].dump();
    }
    f << "\n";
  }
}

CommandRegistrar reg("dem", 40, [](CLI::App& app, AppContext& ctx) {
  auto* sub = app.add_subcommand("dem", "Run one DEM scene file (particles, walls, flow, effects, outputs)");
  auto file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("dem-out");
  sub->add_option("scene", *file, "scene YAML file")->required();
  sub->add_option("--out", *out, "output directory (result.json, CSV tables, VTK snapshots)");
  return std::function<int()>([&ctx, file, out]() {
    const StageSpec* spec = ctx.registry.find("dem");
    if (!spec) {
      std::cerr << "dpiflow: error: this build has no `dem` stage\n";
      return int(kInternal);
    }
    YAML::Node node;
    try {
      node = wf::load_yaml_file(*file);
    } catch (const InputError& e) {
      for (const auto& d : e.diagnostics()) std::cerr << d.format() << "\n";
      return int(kBadInput);
    }
    std::vector<Diagnostic> problems;
    Json params = canonical_params(*spec, node, *file, "", Json::object(), problems);
    if (!problems.empty()) {
      for (const auto& d : problems) std::cerr << d.format() << "\n";
      return int(kBadInput);
    }
    std::filesystem::create_directories(*out);
    StageInput in;
    in.stage = "dem";
    in.params = params;
    in.work_dir = *out;
    in.artefact_dir = *out;
    StageContext sctx;
    StageOutput o;
    try {
      o = spec->run(in, sctx);
    } catch (const StageError& e) {
      std::cerr << *file << ": error: " << e.what() << "\n";
      return int(kTaskFailures);
    }
    for (const auto& w : o.warnings) std::cerr << *file << ": warning: " << w << "\n";
    std::ofstream(*out + "/result.json") << o.result.dump(2) << "\n";
    for (const auto& [name, rows] : o.tables) write_csv(*out + "/" + name + ".csv", rows);
    std::cout << o.result.dump(2) << "\n";
    return int(kOk);
  });
});

}  // namespace
}  // namespace dpiflow::cli
