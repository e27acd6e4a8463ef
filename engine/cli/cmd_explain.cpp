// `dpiflow explain FILE.yaml`: the active effects of a dem scene, or of an impact parameter file, with the
// dimensionless numbers that say whether each matters.
#include <iostream>

#include <yaml-cpp/yaml.h>

#include "engine/cli/commands.hpp"
#include "engine/workflow.hpp"
#include "stages/impact/explain.hpp"

namespace dpiflow::cli {
namespace {

CommandRegistrar reg("explain", 45, [](CLI::App& app, AppContext& ctx) {
  auto* sub =
      app.add_subcommand("explain", "Show which effects of a dem scene or impact parameter file matter");
  auto file = std::make_shared<std::string>();
  auto stage = std::make_shared<std::string>();
  sub->add_option("file", *file, "dem scene or impact parameters (YAML)")->required();
  sub->add_option("--stage", *stage, "dem or impact (default: dem if the file lists particles, else impact)");
  return std::function<int()>([&ctx, file, stage]() {
    YAML::Node node;
    try {
      node = YAML::LoadFile(*file);
    } catch (const YAML::Exception& e) {
      std::cerr << *file << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": error: " << e.msg
                << "\n";
      return int(kBadInput);
    }
    std::string st = *stage;
    if (st.empty()) st = (node["particles"] || node["generate"]) ? "dem" : "impact";
    if (st != "dem" && st != "impact") {
      std::cerr << "dpiflow: error: --stage must be dem or impact\n";
      return int(kBadInput);
    }
    const StageSpec* spec = ctx.registry.find(st);
    if (!spec) {
      std::cerr << "dpiflow: error: this build has no `" << st << "` stage\n";
      return int(kInternal);
    }
    std::vector<Diagnostic> problems;
    Json params = canonical_params(*spec, node, *file, "", Json::object(), problems);
    if (!problems.empty()) {
      for (const auto& d : problems) std::cerr << d.format() << "\n";
      return int(kBadInput);
    }
    const auto lines =
        st == "dem" ? impact::explain_dem_scene(params) : impact::explain_impact_params(params);
    std::cout << *file << " (" << st << "): effects\n" << impact::format_explain(lines);
    return int(kOk);
  });
});

}  // namespace
}  // namespace dpiflow::cli
