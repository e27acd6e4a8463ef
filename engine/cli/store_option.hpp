// The `--store PATH` / `-w WORKFLOW.yaml` option every store-reading command takes, and the mapping of store
// exceptions to exit codes those commands share.
#pragma once
#include <functional>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

namespace dpiflow::cli {

struct StoreOption {
  std::string store;     // --store PATH
  std::string workflow;  // -w WORKFLOW.yaml
};

// Adds --store and -w (mutually exclusive) to `sub`. The returned object outlives setup (captured by the
// runner).
std::shared_ptr<StoreOption> add_store_option(CLI::App* sub);

// The store path: --store as given, or the workflow's `store:` key (default "results/<campaign>.sqlite"),
// resolved relative to the workflow file's directory. Only those two keys of the workflow are read (yaml-cpp
// directly), so a workflow that does not validate still names its store. Throws InputError (file:line:col).
std::string resolve_store_path(const StoreOption& opt);

// The workflow's `campaign:` key (its file, line and key in the InputError when missing or malformed). Used
// as the default campaign of the commands that take -w, so that a workflow's results are what they show.
std::string workflow_campaign(const std::string& workflow);

// --campaign NAME and --all-campaigns (exclusive) of the commands that read a view's rows (query, export,
// tradeoff); scoped_campaign() turns them into the campaign to show.
void add_campaign_options(CLI::App* sub, std::string& campaign, bool& all_campaigns);

// The campaign a store-reading command shows: `given` if set; else, unless `all_campaigns`, the workflow's
// with -w; else "" (every campaign).
std::string scoped_campaign(const StoreOption& opt, const std::string& given, bool all_campaigns);

// A numeric option's check: the value must be 0 or more ("--limit: must be 0 or more (N rows), not -1").
CLI::Validator non_negative(const std::string& meaning);

// --timeout SECONDS (default 60, 0 = none) of the commands that run SQL a user writes (sql, query), and the
// hint the time-limit error gives.
inline constexpr double kDefaultTimeoutS = 60;
void add_timeout_option(CLI::App* sub, double& seconds);
inline const char* timeout_hint() {
  return "--timeout SECONDS changes it, 0 for none";
}

// Runs `body` and turns exceptions into the documented exit codes with a one-line message on stderr:
// QueryError / InputError / a missing store -> kBadInput, StoreBusy -> kStoreBusy, StoreUnusable (not a
// store file, a schema this build cannot read, an unwritable place) -> kStoreUnusable.
int run_store_command(const std::function<int()>& body);

}  // namespace dpiflow::cli
