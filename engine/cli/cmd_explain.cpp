// `dpiflow explain FILE.yaml`: the active effects of a dem scene, an impact parameter file or every
// impact/dem task of a workflow, with the dimensionless numbers that say whether each matters.
#include <iostream>

#include <yaml-cpp/yaml.h>

#include "engine/cli/commands.hpp"
#include "engine/workflow.hpp"
#include "engine/workflow/yaml_load.hpp"
#include "stages/impact/explain.hpp"

namespace dpiflow::cli {
namespace {

// A workflow: every impact or dem task, explained at its first design point (the effects and materials are
// the same across a sweep; the numbers are for that point's velocity).
int explain_workflow(const std::string& file, const StageRegistry& registry) {
  Workflow wf;
  try {
    wf = load_workflow(file, registry);
  } catch (const InputError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << d.format() << "\n";
    return int(kBadInput);
  }
  int shown = 0;
  for (const auto& name : wf.task_names) {
    const TaskSpec* first = nullptr;
    int points = 0;
    for (const auto& t : wf.tasks)
      if (t.name == name && (t.stage == "impact" || t.stage == "dem")) {
        if (!first) first = &t;
        ++points;
      }
    if (!first) continue;
    const Json params = first->params.json();
    const auto lines =
        first->stage == "dem" ? impact::explain_dem_scene(params) : impact::explain_impact_params(params);
    std::cout << file << ": task " << name << " (" << first->stage << ", first of " << points
              << " points: " << first->labels.dump() << "): effects\n"
              << impact::format_explain(lines);
    ++shown;
  }
  if (!shown) {
    std::cerr << file << ": error: the workflow has no impact or dem task to explain\n";
    return int(kBadInput);
  }
  return int(kOk);
}

CommandRegistrar reg("explain", 45, [](CLI::App& app, AppContext& ctx) {
  auto* sub =
      app.add_subcommand("explain", "Show which effects of a dem scene or impact parameter file matter");
  auto file = std::make_shared<std::string>();
  auto stage = std::make_shared<std::string>();
  sub->add_option("file", *file, "dem scene, impact parameters or a workflow (YAML)")->required();
  sub->add_option("--stage", *stage, "dem or impact (default: dem if the file lists particles, else impact)");
  return std::function<int()>([&ctx, file, stage]() {
    YAML::Node node;
    try {
      node = wf::load_yaml_file(*file);
    } catch (const InputError& e) {
      for (const auto& d : e.diagnostics()) std::cerr << d.format() << "\n";
      return int(kBadInput);
    }
    if (node.IsMap() && node["tasks"]) return explain_workflow(*file, ctx.registry);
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
