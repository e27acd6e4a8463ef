// A workflow file, parsed, validated and expanded into tasks with content keys. Nothing here runs anything.
//
// Data flow: workflow.yaml --parse/validate--> Workflow --expand sweeps--> TaskSpecs (canonical params, SI)
//            --hash--> keys. See docs/workflow.md for the file format and docs/canonical-form.md for the
//            keys.
#pragma once
#include <string>
#include <unordered_map>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "engine/core/diagnostic.hpp"
#include "engine/core/json.hpp"
#include "engine/core/json_text.hpp"
#include "engine/core/registry.hpp"
#include "engine/core/sha256.hpp"  // sha256_hex, used for task keys

namespace dpiflow {

struct ExecPolicy {
  std::string executor = "local";  // "local" (child processes), "inline" (in the coordinator), "slurm"
  int retries = 0;                 // extra attempts after a failure (not after a bad-input error)
  double timeout_s = 0;            // 0 = none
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

// Parse, validate and expand. Throws InputError carrying every problem found (file:line:col + key path).
Workflow load_workflow(const std::string& path, const StageRegistry& registry);
Workflow parse_workflow(const std::string& yaml_text, const std::string& file_label,
                        const StageRegistry& registry);

// Validate a YAML mapping of parameters against a stage's schema and return the canonical params (defaults
// applied, SI units, canonical doubles, presets/materials resolved, then the stage's normalize). Problems are
// appended with paths prefixed by `path_prefix` ("tasks.impact.params"). Used for workflow tasks and for
// `dpiflow dem SCENE.yaml`.
Json canonical_params(const StageSpec& spec, const YAML::Node& params, const std::string& file,
                      const std::string& path_prefix, const Json& named_sets,
                      std::vector<Diagnostic>& problems);

// key = sha256(canonical JSON of {stage, version, params, upstream keys}).
std::string task_key(const std::string& stage, const std::string& version, const Json& params,
                     const std::vector<std::string>& upstream);

}  // namespace dpiflow
