// `dpiflow plan` (and `run --dry-run`): per task name, how many tasks are cached and how many would run, why
// each would run (no cached task of its stage, or which parameter paths / version / upstream differ from its
// nearest cached neighbour), and a cost estimate from earlier attempts (median wall s x tasks / jobs).
#pragma once
#include <map>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "engine/workflow.hpp"
#include "store/store.hpp"

namespace dpiflow::run {

// What the plan reads from a store (read-only); an empty source when the store does not exist yet.
class PlanSource {
 public:
  virtual ~PlanSource() = default;
  virtual std::unordered_set<std::string> done_keys(const std::vector<std::string>& keys) = 0;
  virtual std::vector<store::StoredResult> tasks_of_stage(const std::string& stage) = 0;
  virtual std::optional<double> median_wall_s(const std::string& stage) = 0;
  // The partial results among `keys` (key -> inputs record, docs/canonical-form.md); none by default.
  virtual std::unordered_map<std::string, std::string> partial_results(const std::vector<std::string>&) {
    return {};
  }
};

struct PlanOptions {
  std::size_t jobs = 1;
  std::set<std::string> rerun;
  bool verbose = false;  // a line per task
  // Neighbour search is (to run) x (stored) per stage; past this many comparisons only the first tasks of a
  // name get a reason (the rest are counted as "not examined"), unless verbose.
  std::size_t max_comparisons = 4000000;
};

struct PlanTask {
  std::string key;
  bool cached = false;
  std::string reason;  // "" if cached
};

struct PlanName {
  std::string name, stage;
  std::size_t total = 0, cached = 0, to_run = 0;
  std::map<std::string, std::size_t> reasons;  // short reason -> count
  std::optional<double> median_wall_s;
  double estimate_s = 0;        // median x to_run / jobs (0 if unknown)
  std::vector<PlanTask> tasks;  // verbose only
};

struct Plan {
  std::vector<PlanName> names;
  std::size_t total = 0, cached = 0, to_run = 0;
  double estimate_s = 0;
  bool estimate_complete = true;  // false if some stage has no earlier attempt
  std::string format(bool verbose) const;
};

Plan make_plan(const Workflow& wf, PlanSource& src, const PlanOptions& opt);

// Leaf paths where two JSON documents differ ("carrier.diameter", "angles[2]"), sorted.
std::vector<std::string> differing_paths(const Json& a, const Json& b);

}  // namespace dpiflow::run
