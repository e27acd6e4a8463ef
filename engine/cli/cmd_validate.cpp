// `dpiflow validate WORKFLOW.yaml`: everything a run checks, before anything runs. Prints every problem
// (FILE:LINE:COL: error: PATH: MESSAGE) and exits 2, or a summary of the expanded campaign and exits 0.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>

#include "engine/cli/commands.hpp"
#include "engine/core/units.hpp"
#include "engine/workflow.hpp"

namespace dpiflow::cli {
namespace {

struct ValidateOptions {
  std::string file;
  bool print_tasks = false;
  bool json = false;
};

// Display unit of each parameter path, from the stages the workflow uses (the task's own stage first).
class LabelFormatter {
 public:
  LabelFormatter(const Workflow& wf, const StageRegistry& reg) : reg_(reg) {
    for (const auto& t : wf.tasks)
      if (const StageSpec* s = reg.find(t.stage))
        for (const auto& p : s->params) any_.emplace(p.path, &p);
  }
  std::string text(const TaskSpec& t) const {
    std::string out;
    for (const auto& [path, v] : t.labels.items()) {
      if (!out.empty()) out += " ";
      out += path + "=" + value(t.stage, path, v);
    }
    return out;
  }

 private:
  const StageRegistry& reg_;
  std::map<std::string, const ParamSpec*> any_;

  const ParamSpec* spec_of(const std::string& stage, const std::string& path) const {
    if (const StageSpec* s = reg_.find(stage))
      for (const auto& p : s->params)
        if (p.path == path) return &p;
    auto it = any_.find(path);
    return it == any_.end() ? nullptr : it->second;
  }
  std::string value(const std::string& stage, const std::string& path, const Json& v) const {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number_float()) {
      const ParamSpec* p = spec_of(stage, path);
      std::string unit = p ? (p->display_unit.empty() ? p->unit : p->display_unit) : "";
      std::string s = format_quantity(v.get<double>(), unit);
      for (auto& c : s)
        if (c == ' ') c = '_';
      return s;
    }
    return v.dump();
  }
};

int report_problems(const InputError& e, const ValidateOptions& o) {
  if (o.json) {
    Json out = {{"ok", false}, {"file", o.file}, {"problems", Json::array()}};
    for (const auto& d : e.diagnostics())
      out["problems"].push_back({{"file", d.file},
                                 {"line", d.line},
                                 {"column", d.column},
                                 {"path", d.path},
                                 {"message", d.message}});
    std::cout << out.dump(2) << "\n";
  } else {
    for (const auto& d : e.diagnostics()) std::cerr << d.format() << "\n";
    const auto n = e.diagnostics().size();
    std::cerr << o.file << ": " << n << (n == 1 ? " problem" : " problems") << ", nothing was run\n";
  }
  return kBadInput;
}

int run_validate(const ValidateOptions& o, const AppContext& ctx) {
  Workflow wf;
  try {
    wf = load_workflow(o.file, ctx.registry);
  } catch (const InputError& e) {
    return report_problems(e, o);
  }
  // tasks per workflow task name, in file order, then the prerequisites per stage
  std::map<std::string, std::size_t> per_name;
  std::map<std::string, std::size_t> prereq;
  std::map<std::string, std::string> stage_of;
  for (const auto& t : wf.tasks) {
    const bool declared =
        std::find(wf.task_names.begin(), wf.task_names.end(), t.name) != wf.task_names.end();
    (declared ? per_name : prereq)[t.name]++;
    stage_of[t.name] = t.stage + " v" + t.version;
  }
  LabelFormatter labels(wf, ctx.registry);
  if (o.json) {
    Json out = {{"ok", true},
                {"file", o.file},
                {"campaign", wf.campaign},
                {"store", wf.store_path},
                {"tasks_per_name", Json::object()},
                {"prerequisites", Json::object()},
                {"total", wf.tasks.size()}};
    for (const auto& n : wf.task_names) out["tasks_per_name"][n] = per_name[n];
    for (const auto& [n, c] : prereq) out["prerequisites"][n] = c;
    if (o.print_tasks) {
      out["tasks"] = Json::array();
      for (const auto& t : wf.tasks)
        out["tasks"].push_back({{"key", t.key},
                                {"name", t.name},
                                {"stage", t.stage},
                                {"version", t.version},
                                {"labels", t.labels},
                                {"upstream", t.upstream}});
    }
    std::cout << out.dump(2) << "\n";
    return kOk;
  }
  if (o.print_tasks) {
    for (const auto& t : wf.tasks) {
      std::printf("%.12s  %-14s %s\n", t.key.c_str(), t.name.c_str(), labels.text(t).c_str());
    }
    std::printf("\n");
  }
  std::printf("workflow  %s: ok\ncampaign  %s\nstore     %s\ntasks:\n", o.file.c_str(), wf.campaign.c_str(),
              wf.store_path.c_str());
  for (const auto& n : wf.task_names)
    std::printf("  %-22s %8zu  (%s)\n", n.c_str(), per_name[n],
                stage_of.count(n) ? stage_of[n].c_str() : "-");
  if (!prereq.empty()) {
    std::printf("prerequisites:\n");
    for (const auto& [n, c] : prereq) std::printf("  %-22s %8zu  (%s)\n", n.c_str(), c, stage_of[n].c_str());
  }
  std::printf("total                    %8zu tasks\n", wf.tasks.size());
  return kOk;
}

CommandRegistrar reg("validate", 20, [](CLI::App& app, AppContext& ctx) {
  auto* sub =
      app.add_subcommand("validate",
                         "Check a workflow file before anything runs: every problem at once, with "
                         "file:line:column and key path (exit 2), or a summary of its tasks (exit 0)");
  auto o = std::make_shared<ValidateOptions>();
  sub->add_option("workflow", o->file, "the workflow YAML file")->required();
  sub->add_flag("--print-tasks", o->print_tasks, "also list every task: key prefix, name, labels");
  sub->add_flag("--json", o->json, "print the summary (or the problems) as JSON on stdout");
  return std::function<int()>([&ctx, o]() { return run_validate(*o, ctx); });
});

}  // namespace
}  // namespace dpiflow::cli
