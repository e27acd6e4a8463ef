// Parameters against a stage's declared schema: presets (`material:`, `use:`), types, units, ranges, choices,
// defaults, then the stage's normalize and check hooks. The result is the canonical parameter document.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/core/stage.hpp"
#include "engine/workflow/tree.hpp"

namespace dpiflow::wf {

// A stage's parameter declarations, indexed by dotted path, with their defaults converted once.
class Schema {
 public:
  explicit Schema(const StageSpec& spec);
  const StageSpec& spec() const { return *spec_; }
  // Index of the declared parameter at `path`, or -1.
  int find(const std::string& path) const;
  // True if `path` is a proper prefix of a declared parameter ("carrier" for "carrier.diameter"; "" always).
  bool is_group(const std::string& path) const;
  // True if `path` is inside a declared Object parameter ("scene.particles" under Object "scene").
  bool inside_object(const std::string& path) const;
  const std::vector<std::string>& children(const std::string& group) const;  // next segments under a group
  const std::vector<std::string>& all_paths() const { return paths_; }
  const ParamSpec& param(int i) const { return spec_->params[static_cast<std::size_t>(i)]; }
  std::size_t size() const { return spec_->params.size(); }
  // Whether a path may be swept or set (declared, a preset key of a group, inside an Object param, open
  // params).
  bool settable(const std::string& path) const;
  // "did you mean" text for an unknown path ("" if nothing is close).
  std::string hint(const std::string& path) const;
  // The canonical default of parameter i (null if required); converted once.
  const Json& default_of(int i) const { return defaults_[static_cast<std::size_t>(i)]; }
  // A stage preset as a tree, built once ("materials" or "sets", name); null if the stage has none of that
  // name.
  NodeP preset(const std::string& block, const std::string& name) const;
  // The same preset applied at `group` ("wall", "" for the top level): only the keys this schema can take
  // there (declared parameters, groups, values inside Object parameters, `material`/`use` chains; everything
  // for open params). A built-in material describes a substance, and a stage may need only some of its
  // properties (the impact stage's wall has no density). Cached.
  NodeP preset_at(const std::string& block, const std::string& name, const std::string& group) const;

 private:
  const StageSpec* spec_;
  std::unordered_map<std::string, int> index_;
  std::unordered_map<std::string, std::vector<std::string>> children_;
  std::vector<std::string> paths_;
  std::vector<Json> defaults_;
  mutable std::unordered_map<std::string, NodeP> presets_;
  mutable std::unordered_map<std::string, NodeP> presets_at_;
  NodeP filtered(const NodeP& n, const std::string& group) const;
};

// The named parameter sets of a workflow: its `materials:` and `sets:` blocks (mappings of name -> mapping),
// or null.
struct NamedSets {
  NodeP materials;
  NodeP sets;
};

struct CanonContext {
  FileP file;                    // for problems located nowhere else
  std::string prefix;            // key path of the params mapping, "tasks.impact.params"
  const Node* anchor = nullptr;  // where to report missing parameters and hook problems (the task or params)
  const NamedSets* named = nullptr;
  std::function<std::string()> describe_point;  // " (velocity=5 m/s, ...)" for hook problems; may be empty
};

// Canonical params of one task from its merged parameter tree (params + the sweep point). Problems are
// appended. Returns the document even when it has problems (the caller decides).
Json canonicalize(const Schema& schema, const NodeP& params, const CanonContext& ctx, Problems& problems);

// Convert one value against one declaration (type, unit, range, choices). `path` names it in messages.
// Returns null JSON (and adds a problem) when invalid.
Json convert_param(const ParamSpec& p, const Node& value, const std::string& path, Problems& problems);

// A number in SI from a scalar node ("100 um", 1e-4), or nullopt with *error ("" if the node is not a
// scalar).
std::optional<double> quantity_of(const Node& n, const std::string& si_unit, std::string* error);

// The canonical value of a parameter's default (as it would be written in a workflow file).
Json default_value(const ParamSpec& p, Problems& problems);

}  // namespace dpiflow::wf
