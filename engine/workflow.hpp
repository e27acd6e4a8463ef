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

#include "engine/core/campaign.hpp"
#include "engine/core/diagnostic.hpp"
#include "engine/core/json.hpp"
#include "engine/core/json_text.hpp"
#include "engine/core/registry.hpp"
#include "engine/core/sha256.hpp"  // sha256_hex, used for task keys

namespace dpiflow {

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
