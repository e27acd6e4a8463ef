// A campaign as the engine runs it and the store records it: its tasks with their content keys, upstream
// keys, labels and execution policy. Plain data: engine/workflow.hpp makes one from a workflow file.
#pragma once
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/core/json.hpp"
#include "engine/core/json_text.hpp"

namespace dpiflow {

// How a task goes to Slurm (`executor: {type: slurm, ...}`, docs/running.md "On a cluster"). Tasks whose
// SlurmPolicy is equal share job arrays; "" / 0 = leave it to the cluster's defaults.
struct SlurmPolicy {
  std::string partition, account;
  double time_s = 0;      // --time per array element (0: the task timeout x pack, else the default)
  double mem_mb = 0;      // --mem per array element
  int cpus_per_task = 0;  // --cpus-per-task
  int max_running = 0;    // array throttle (--array=...%N); 0 = none
  int pack = 1;           // tasks run one after another in one array element
  int array_size = 0;     // elements per array at most; 0 = the cluster's MaxArraySize (also the cap)
  std::vector<std::string> sbatch_options;  // passed to sbatch as they are
  double retry_time_factor = 1;             // a retry after TIMEOUT asks for time_s x this
  double retry_mem_factor = 1;              // a retry after OUT_OF_MEMORY asks for mem_mb x this
  bool operator==(const SlurmPolicy&) const = default;
};

struct ExecPolicy {
  std::string executor = "local";  // "local" (child processes), "inline" (in the coordinator), "slurm"
  int retries = 0;                 // extra attempts after a failure (not after a bad-input error)
  double timeout_s = 0;            // 0 = none
  SlurmPolicy slurm;               // executor "slurm" only
};

struct TaskSpec {
  std::string key;   // 64 hex digits, sha256 of the canonical identity (docs/canonical-form.md)
  std::string name;  // workflow task name ("impact"); a prerequisite gets its stage name ("coating")
  std::string stage;
  std::string version;  // stage version incl. any version_suffix
  JsonText params;      // canonical: defaults applied, SI, rounded with canonical_double, sorted keys
  Json labels;  // flat {"carrier.diameter": 1e-4, "velocity": 15}: what identifies it for group_by/match
  std::vector<std::string> upstream;        // keys, in input order (prerequisite first, then `needs` order)
  std::vector<std::string> upstream_names;  // workflow task name of each upstream (same order)
  ExecPolicy policy;
  int min_inputs =
      -1;  // fan-in only: tolerated failed inputs are up to upstream.size() - min_inputs; -1 = all
};

struct Workflow {
  std::string file;  // path as given
  std::string campaign;
  std::string store_path;               // resolved relative to the workflow file's directory
  std::vector<std::string> task_names;  // workflow task names, in file order
  std::vector<TaskSpec> tasks;          // unique keys, topologically ordered (every upstream comes first)
  std::unordered_map<std::string, std::size_t> index;  // key -> position in tasks
};

}  // namespace dpiflow
