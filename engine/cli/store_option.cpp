#include "engine/cli/store_option.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <yaml-cpp/yaml.h>

#include "engine/cli/commands.hpp"
#include "engine/core/diagnostic.hpp"
#include "engine/workflow/yaml_load.hpp"
#include "store/query.hpp"
#include "store/store.hpp"

namespace fs = std::filesystem;

namespace dpiflow::cli {

std::shared_ptr<StoreOption> add_store_option(CLI::App* sub) {
  auto opt = std::make_shared<StoreOption>();
  auto* s = sub->add_option("--store", opt->store, "the store file (SQLite)");
  auto* w =
      sub->add_option("-w,--workflow", opt->workflow, "use the store named by this workflow's `store:` key");
  s->excludes(w);
  w->excludes(s);
  return opt;
}

std::string resolve_store_path(const StoreOption& opt) {
  if (!opt.store.empty()) return opt.store;
  auto fail = [&](int line, int col, const std::string& path, const std::string& msg) {
    Diagnostic d;
    d.file = opt.workflow;
    d.line = line;
    d.column = col;
    d.path = path;
    d.message = msg;
    return InputError({d});
  };
  if (opt.workflow.empty()) throw fail(0, 0, "", "give the store with --store PATH or -w WORKFLOW.yaml");
  std::error_code ec;
  if (!fs::exists(opt.workflow, ec)) throw fail(0, 0, "", "no such workflow file");
  const YAML::Node root = wf::load_yaml_file(opt.workflow);
  if (!root.IsMap()) throw fail(1, 1, "", "a workflow is a mapping with `campaign:` and `tasks:`");
  std::string store;
  if (auto s = root["store"]) {
    if (!s.IsScalar() || s.Scalar().empty())
      throw fail(s.Mark().line + 1, s.Mark().column + 1, "store", "expected a file path");
    store = s.Scalar();
  } else {
    auto c = root["campaign"];
    if (!c)
      throw fail(1, 1, "campaign", "missing (needed to name the default store results/<campaign>.sqlite)");
    if (!c.IsScalar() || c.Scalar().empty())
      throw fail(c.Mark().line + 1, c.Mark().column + 1, "campaign", "expected a name");
    store = "results/" + c.Scalar() + ".sqlite";
  }
  fs::path p(store);
  if (p.is_relative()) p = fs::path(opt.workflow).parent_path() / p;
  return p.lexically_normal().string();
}

std::string workflow_campaign(const std::string& workflow) {
  Diagnostic d;
  d.file = workflow;
  d.path = "campaign";
  try {
    const YAML::Node root = wf::load_yaml_file(workflow);
    const YAML::Node c = root.IsMap() ? root["campaign"] : YAML::Node();
    if (c && c.IsScalar() && !c.Scalar().empty()) return c.Scalar();
    d.line = c ? c.Mark().line + 1 : 1;
    d.column = c ? c.Mark().column + 1 : 1;
    d.message = "missing: give the campaign on the command line or a `campaign:` key in the workflow";
  } catch (const YAML::Exception& e) {
    d.line = e.mark.line + 1;
    d.column = e.mark.column + 1;
    d.path = "";
    d.message = "malformed YAML: " + e.msg;
  }
  throw InputError({d});
}

void add_campaign_options(CLI::App* sub, std::string& campaign, bool& all_campaigns) {
  auto* camp = sub->add_option("--campaign", campaign,
                               "only tasks of this campaign (default with -w: the workflow's)");
  sub->add_flag("--all-campaigns", all_campaigns, "rows of every campaign in the store")->excludes(camp);
}

std::string scoped_campaign(const StoreOption& opt, const std::string& given, bool all_campaigns) {
  if (!given.empty() || all_campaigns || opt.workflow.empty()) return given;
  return workflow_campaign(opt.workflow);
}

CLI::Validator non_negative(const std::string& meaning) {
  return CLI::Validator(
      [meaning](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || !end || *end != '\0' || !(v >= 0))
          return "must be 0 or more (" + meaning + "), not " + s;
        return "";
      },
      ">= 0");
}

void add_timeout_option(CLI::App* sub, double& seconds) {
  sub->add_option("--timeout", seconds, "stop a statement that runs longer than SECONDS (0: no limit)")
      ->check(non_negative("seconds; 0 for no limit"))
      ->capture_default_str();
}

int run_store_command(const std::function<int()>& body) {
  try {
    return body();
  } catch (const store::QueryError& e) {
    std::cerr << "dpiflow: error: " << e.what() << "\n";
    return kBadInput;
  } catch (const store::StoreBusy& e) {
    std::cerr << "dpiflow: error: " << e.what() << "\n";
    return kStoreBusy;
  } catch (const store::StoreUnusable& e) {
    std::cerr << "dpiflow: error: " << e.what() << "\n";
    return kStoreUnusable;
  } catch (const store::StoreError& e) {
    // A missing store is the user's input (a wrong path); anything else is internal.
    std::string msg = e.what();
    std::cerr << "dpiflow: error: " << msg << "\n";
    return msg.rfind("no store at", 0) == 0 ? kBadInput : kInternal;
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return kBadInput;
  }
}

}  // namespace dpiflow::cli
