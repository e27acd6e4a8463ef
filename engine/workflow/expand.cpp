// Expansion of task declarations into tasks: sweep points x upstream tasks (point to point, fan-in by
// group_by, pairing by match), prerequisites (shared, deduplicated by key), labels and keys. Upstream values
// are indexed in hash maps by their canonical text, so matching is linear in the number of tasks.
#include <algorithm>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "engine/core/json_path.hpp"
#include "engine/core/registry.hpp"
#include "engine/core/units.hpp"
#include "engine/workflow/canonical_json.hpp"
#include "engine/workflow/decl.hpp"

namespace dpiflow::wf {
namespace {

// The value of `path` for a task: its labels first, then its canonical parameters (parsed from their text
// into *params the first time they are needed).
const Json* value_at(const TaskSpec& t, const std::string& path, std::optional<Json>& params) {
  if (t.labels.is_object()) {
    auto it = t.labels.find(path);
    if (it != t.labels.end()) return &*it;
  }
  if (!params) params = t.params.json();
  return json_at(*params, path);
}

const Json* json_at(const Json& doc, const std::vector<std::string>& segs) {
  const Json* cur = &doc;
  for (const auto& s : segs) {
    if (!cur->is_object()) return nullptr;
    auto it = cur->find(s);
    if (it == cur->end()) return nullptr;
    cur = &*it;
  }
  return cur;
}

std::string short_text(const Node& n) {
  if (n.kind == Node::Kind::Scalar) return n.text;
  if (n.kind == Node::Kind::Value) return n.value.is_string() ? n.value.get<std::string>() : n.value.dump();
  return n.describe();
}

class Expander {
 public:
  Expander(ParsedWorkflow& pw, const StageRegistry& reg, Workflow& wf, Problems& p)
      : pw_(pw), registry_(reg), wf_(wf), problems_(p) {}

  void run() {
    of_decl_.resize(pw_.decls.size());
    std::vector<char> skip(pw_.decls.size(), 0);
    std::unordered_map<std::string, std::size_t> by_name;
    for (std::size_t i = 0; i < pw_.decls.size(); ++i) by_name[pw_.decls[i].name] = i;
    reserve(by_name);
    for (std::size_t i : pw_.order) {
      TaskDecl& d = pw_.decls[i];
      bool broken = !d.ok || !d.spec;
      std::vector<std::size_t> ups;
      for (const auto& n : d.needs) {
        auto it = by_name.find(n);
        if (it == by_name.end() || skip[it->second])
          broken = true;
        else
          ups.push_back(it->second);
      }
      if (broken || problems_.full()) {
        skip[i] = 1;
        continue;
      }
      const std::size_t before = problems_.total();
      seen_.clear();
      expand_decl(d, i, ups);
      if (of_decl_[i].empty() && problems_.total() > before) skip[i] = 1;
    }
  }

 private:
  ParsedWorkflow& pw_;
  const StageRegistry& registry_;
  Workflow& wf_;
  Problems& problems_;
  std::vector<std::vector<std::size_t>> of_decl_;  // task indices of each declaration, in expansion order
  std::unordered_map<std::string, std::size_t>
      prereq_cache_;  // stage + canonical derived params -> task index
  std::unordered_map<std::string, std::unique_ptr<Schema>> prereq_schemas_;
  std::unordered_set<std::size_t> seen_;  // tasks of the declaration being expanded
  // The first task's parameter text of each declaration (and prerequisite stage): the others are kept as
  // their differences from it (JsonText::against).
  std::unordered_map<const TaskDecl*, std::shared_ptr<const JsonText::Base>> bases_;
  std::unordered_map<std::string, std::shared_ptr<const JsonText::Base>> prereq_bases_;

  static JsonText compact(std::shared_ptr<const JsonText::Base>& base, const Json& params) {
    std::string text = params.dump();
    if (!base) {
      base = JsonText::make_base(text);
      JsonText whole;
      whole = params;
      return whole;
    }
    return JsonText::against(base, text);
  }

  // Reserve the task table from an estimate, so that it is not reallocated (and held twice) while it grows.
  void reserve(const std::unordered_map<std::string, std::size_t>& by_name) {
    std::vector<double> est(pw_.decls.size(), 0);
    double total = 0;
    for (std::size_t i : pw_.order) {
      const TaskDecl& d = pw_.decls[i];
      double n = static_cast<double>(std::max<std::size_t>(1, d.sweep.points.size()));
      if (!d.needs.empty() && d.group_by.empty()) {
        auto it = by_name.find(d.needs[0]);
        if (it != by_name.end()) n *= std::max(1.0, est[it->second]);
      }
      est[i] = n;
      total += d.spec && d.spec->prerequisite ? n * 1.05 : n;
    }
    const auto want = static_cast<std::size_t>(std::min(total + 16, 2e7));
    wf_.tasks.reserve(want);
    wf_.index.reserve(want);
  }

  struct Upstream {
    std::vector<std::string> keys, names;
    Json labels = Json::object();
  };

  // The canonical parameters, labels and key of one task; adds it (deduplicated) and returns its index.
  std::optional<std::size_t> make_task(const TaskDecl& d, const std::vector<std::pair<int, NodeP>>& point,
                                       const Upstream& up, int min_inputs) {
    NodeP tree = d.params;
    for (const auto& [dim, node] : point) {
      std::string err;
      NodeP next = set_path(tree, d.sweep.dims[static_cast<std::size_t>(dim)].segs, node, &err);
      if (!next) {
        problems_.add(node.get(), node->where, err);
        return std::nullopt;
      }
      tree = next;
    }
    CanonContext ctx;
    ctx.file = pw_.file;
    ctx.prefix = "tasks." + d.name + ".params";
    ctx.anchor = d.params && d.params->line ? d.params.get() : d.node.get();
    ctx.named = &pw_.named;
    if (!point.empty())
      ctx.describe_point = [&]() {
        std::string s = " (sweep point:";
        for (const auto& [dim, node] : point)
          s += " " + d.sweep.dims[static_cast<std::size_t>(dim)].path + "=" + short_text(*node);
        return s + ")";
      };
    const std::size_t before = problems_.total();
    TaskSpec t;
    const Json params = canonicalize(*d.schema, tree, ctx, problems_);
    if (problems_.total() > before) return std::nullopt;
    t.name = d.name;
    t.stage = d.spec->name;
    t.labels = up.labels;
    for (const auto& [dim, node] : point) {
      const auto& sd = d.sweep.dims[static_cast<std::size_t>(dim)];
      const Json* v = json_at(params, sd.segs);
      t.labels[sd.path] = v ? *v : to_json(*node);
    }
    if (d.spec->prerequisite) {
      auto pre = prerequisite(*d.spec, params, d, 0, d.policy);
      if (!pre) return std::nullopt;
      t.upstream.push_back(wf_.tasks[*pre].key);
      t.upstream_names.push_back(wf_.tasks[*pre].name);
    }
    t.upstream.insert(t.upstream.end(), up.keys.begin(), up.keys.end());
    t.upstream_names.insert(t.upstream_names.end(), up.names.begin(), up.names.end());
    t.policy = d.policy;
    t.min_inputs = min_inputs;
    auto version = stage_version(*d.spec, params, d);
    if (!version) return std::nullopt;
    t.version = *version;
    t.key = task_key(t.stage, t.version, params, t.upstream);
    if (wf_.index.count(t.key)) return wf_.index.find(t.key)->second;  // a duplicate: no text needed
    t.params = compact(bases_[&d], params);
    return add(std::move(t));
  }

  std::optional<std::string> stage_version(const StageSpec& spec, const Json& params, const TaskDecl& d) {
    if (!spec.version_suffix) return spec.version;
    try {
      const std::string suffix = spec.version_suffix(params);
      return suffix.empty() ? spec.version : spec.version + "+" + suffix;
    } catch (const std::exception& e) {
      problems_.add(d.node.get(), "tasks." + d.name, "stage '" + spec.name + "': " + e.what());
      return std::nullopt;
    }
  }

  std::size_t add(TaskSpec t) {
    auto it = wf_.index.find(t.key);
    if (it != wf_.index.end()) return it->second;
    const std::size_t i = wf_.tasks.size();
    wf_.index.emplace(t.key, i);
    wf_.tasks.push_back(std::move(t));
    return i;
  }

  std::optional<std::size_t> prerequisite(const StageSpec& spec, const Json& params, const TaskDecl& d,
                                          int depth, const ExecPolicy& policy) {
    const std::string where = "tasks." + d.name;
    const auto& pre = *spec.prerequisite;
    if (depth > 8) {
      problems_.add(d.node.get(), where, "prerequisites nest too deeply (a cycle between stages?)");
      return std::nullopt;
    }
    const StageSpec* ps = registry_.find(pre.stage);
    if (!ps) {
      problems_.add(d.node.get(), where,
                    "stage '" + spec.name + "' needs the prerequisite stage '" + pre.stage +
                        "', which is not built in");
      return std::nullopt;
    }
    Json derived;
    try {
      derived = pre.derive(params);
    } catch (const std::exception& e) {
      problems_.add(d.node.get(), where, "prerequisite '" + pre.stage + "': " + e.what());
      return std::nullopt;
    }
    const std::string cache_key = pre.stage + '\n' + canonical_json(derived);
    if (auto it = prereq_cache_.find(cache_key); it != prereq_cache_.end()) return it->second;
    auto& schema = prereq_schemas_[pre.stage];
    if (!schema) schema = std::make_unique<Schema>(*ps);
    CanonContext ctx;
    ctx.file = pw_.file;
    ctx.prefix = where + ".<prerequisite " + pre.stage + ">";
    ctx.anchor = d.node.get();
    ctx.named = &pw_.named;
    const std::size_t before = problems_.total();
    TaskSpec t;
    const Json pre_params =
        canonicalize(*schema, from_json(derived, pw_.file, d.node->line, d.node->column, ""), ctx, problems_);
    if (problems_.total() > before) return std::nullopt;
    t.name = ps->name;
    t.stage = ps->name;
    t.labels = Json::object();
    t.policy = policy;
    if (ps->prerequisite) {
      auto up = prerequisite(*ps, pre_params, d, depth + 1, policy);
      if (!up) return std::nullopt;
      t.upstream.push_back(wf_.tasks[*up].key);
      t.upstream_names.push_back(wf_.tasks[*up].name);
    }
    auto version = stage_version(*ps, pre_params, d);
    if (!version) return std::nullopt;
    t.version = *version;
    t.key = task_key(t.stage, t.version, pre_params, t.upstream);
    t.params = compact(prereq_bases_[pre.stage], pre_params);
    const std::size_t i = add(std::move(t));
    prereq_cache_.emplace(cache_key, i);
    return i;
  }

  // The canonical text of the values of `paths` for task t ("" and *missing set if one is absent).
  std::string value_key(const TaskSpec& t, const std::vector<std::string>& paths, std::string* missing,
                        Json* values) {
    std::string k;
    std::optional<Json> params;
    for (const auto& p : paths) {
      const Json* v = value_at(t, p, params);
      if (!v) {
        *missing = p;
        return "";
      }
      if (values) (*values)[p] = *v;
      append_canonical(*v, k);
      k += '\x1f';
    }
    return k;
  }

  std::string label_names(const std::vector<std::size_t>& tasks) {
    std::vector<std::string> names;
    for (std::size_t i : tasks) {
      for (const auto& [k, v] : wf_.tasks[i].labels.items())
        if (std::find(names.begin(), names.end(), k) == names.end()) names.push_back(k);
      if (names.size() > 20) break;
    }
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
    return s.empty() ? "none" : s;
  }

  void add_for_points(const TaskDecl& d, std::size_t di, const Upstream& up, int min_inputs) {
    for (const auto& point : d.sweep.points) {
      auto t = make_task(d, point, up, min_inputs);
      if (t && seen_.insert(*t).second) of_decl_[di].push_back(*t);
      if (problems_.full()) return;
    }
  }

  void expand_decl(const TaskDecl& d, std::size_t di, const std::vector<std::size_t>& ups) {
    if (ups.empty()) {
      add_for_points(d, di, Upstream{}, -1);
      return;
    }
    if (!d.group_by.empty()) return fan_in(d, di, ups);
    if (!d.match.empty()) return pairing(d, di, ups);
    // point to point: one task per task of the first need; every other need must have exactly one task
    for (std::size_t k = 1; k < ups.size(); ++k) {
      const auto n = of_decl_[ups[k]].size();
      if (n != 1) {
        problems_.add(d.needs_nodes[k].get(), d.needs_nodes[k]->where,
                      "'" + d.needs[k] + "' has " + std::to_string(n) +
                          " tasks: say how to pair them with those of '" + d.needs[0] +
                          "' using `match: PATH` "
                          "(or gather them with `group_by: PATH`)");
        return;
      }
    }
    for (std::size_t u : of_decl_[ups[0]]) {
      Upstream up;
      up.keys.push_back(wf_.tasks[u].key);
      up.names.push_back(d.needs[0]);
      up.labels = wf_.tasks[u].labels;
      for (std::size_t k = 1; k < ups.size(); ++k) {
        up.keys.push_back(wf_.tasks[of_decl_[ups[k]][0]].key);
        up.names.push_back(d.needs[k]);
      }
      add_for_points(d, di, up, -1);
      if (problems_.full()) return;
    }
  }

  void fan_in(const TaskDecl& d, std::size_t di, const std::vector<std::size_t>& ups) {
    struct Group {
      Json values = Json::object();
      std::vector<std::pair<std::size_t, std::size_t>> members;  // (task index, index into needs)
    };
    std::unordered_map<std::string, std::size_t> index;
    std::vector<Group> groups;
    std::vector<std::size_t> all;
    std::size_t missing_count = 0;
    std::string missing_path;
    for (std::size_t k = 0; k < ups.size(); ++k)
      for (std::size_t u : of_decl_[ups[k]]) {
        all.push_back(u);
        std::string missing;
        Json values = Json::object();
        const std::string vk = value_key(wf_.tasks[u], d.group_by, &missing, &values);
        if (!missing.empty()) {
          ++missing_count;
          missing_path = missing;
          continue;
        }
        auto [it, fresh] = index.emplace(vk, groups.size());
        if (fresh) groups.push_back({std::move(values), {}});
        groups[it->second].members.emplace_back(u, k);
      }
    if (missing_count) {
      std::string msg = groups.empty()
                            ? "no task of " + needs_text(d) + " has a value for '" + missing_path + "'"
                            : std::to_string(missing_count) + " of " + std::to_string(all.size()) +
                                  " tasks of " + needs_text(d) + " have no value for '" + missing_path + "'";
      msg += " (their labels: " + label_names(all) + ")";
      problems_.add(d.group_by_node.get(), d.group_by_node->where, msg);
      return;
    }
    if (!min_inputs_fit(d, groups)) return;
    for (auto& g : groups) {
      // the group is a set: sorted by key, its key does not depend on the order of the file or the sweep
      std::sort(g.members.begin(), g.members.end(), [&](const auto& a, const auto& b) {
        return wf_.tasks[a.first].key < wf_.tasks[b.first].key;
      });
      Upstream up;
      up.keys.reserve(g.members.size());
      up.names.reserve(g.members.size());
      for (const auto& [u, k] : g.members) {
        up.keys.push_back(wf_.tasks[u].key);
        up.names.push_back(d.needs[k]);
      }
      std::vector<std::pair<std::size_t, std::size_t>>().swap(g.members);
      up.labels = g.values;
      add_for_points(d, di, up, d.min_inputs);
      if (problems_.full()) return;
    }
  }

  // min_inputs holds per group: every group must gather at least that many inputs.
  template <class Group>
  bool min_inputs_fit(const TaskDecl& d, const std::vector<Group>& groups) {
    if (d.min_inputs < 0 || groups.empty()) return true;
    const Group* smallest = &groups.front();
    for (const auto& g : groups)
      if (g.members.size() < smallest->members.size()) smallest = &g;
    const std::size_t n = smallest->members.size();
    if (std::size_t(d.min_inputs) <= n) return true;
    const wf::Entry* e = d.node ? d.node->find("min_inputs") : nullptr;
    const wf::Node* at = e ? e->value.get() : d.node.get();
    std::string msg = "min_inputs is " + std::to_string(d.min_inputs) + ", but the group " +
                      smallest->values.dump() + " gathers only " + std::to_string(n) + " input" +
                      (n == 1 ? "" : "s") + " (of " + needs_text(d) + "; " + std::to_string(groups.size()) +
                      " group" + (groups.size() == 1 ? "" : "s") + ")";
    problems_.add(at, "tasks." + d.name + ".min_inputs", msg);
    return false;
  }

  std::string needs_text(const TaskDecl& d) {
    std::string s;
    for (const auto& n : d.needs) s += (s.empty() ? "'" : ", '") + n + "'";
    return s;
  }

  void pairing(const TaskDecl& d, std::size_t di, const std::vector<std::size_t>& ups) {
    // index every other need's tasks by their match value
    std::vector<std::unordered_map<std::string, std::vector<std::size_t>>> idx(ups.size());
    for (std::size_t k = 1; k < ups.size(); ++k) {
      std::size_t missing_count = 0;
      std::string missing_path;
      for (std::size_t u : of_decl_[ups[k]]) {
        std::string missing;
        const std::string vk = value_key(wf_.tasks[u], d.match, &missing, nullptr);
        if (!missing.empty()) {
          ++missing_count;
          missing_path = missing;
          continue;
        }
        idx[k][vk].push_back(u);
      }
      if (missing_count) {
        problems_.add(d.match_node.get(), d.match_node->where,
                      std::to_string(missing_count) + " of " + std::to_string(of_decl_[ups[k]].size()) +
                          " tasks of '" + d.needs[k] + "' have no value for '" + missing_path +
                          "' (their labels: " + label_names(of_decl_[ups[k]]) + ")");
        return;
      }
      for (auto& [v, list] : idx[k])
        std::sort(list.begin(), list.end(),
                  [&](std::size_t a, std::size_t b) { return wf_.tasks[a].key < wf_.tasks[b].key; });
    }
    std::unordered_map<std::string, char> unmatched_reported;
    for (std::size_t u : of_decl_[ups[0]]) {
      std::string missing;
      Json values = Json::object();
      const std::string vk = value_key(wf_.tasks[u], d.match, &missing, &values);
      if (!missing.empty()) {
        problems_.add(d.match_node.get(), d.match_node->where,
                      "a task of '" + d.needs[0] + "' has no value for '" + missing +
                          "' (its labels: " + label_names({u}) + ")");
        return;
      }
      Upstream up;
      up.keys.push_back(wf_.tasks[u].key);
      up.names.push_back(d.needs[0]);
      up.labels = wf_.tasks[u].labels;
      bool ok = true;
      for (std::size_t k = 1; k < ups.size(); ++k) {
        auto it = idx[k].find(vk);
        if (it == idx[k].end()) {
          if (unmatched_reported.emplace(std::to_string(k) + vk, 1).second)
            problems_.add(d.match_node.get(), d.match_node->where,
                          "no task of '" + d.needs[k] + "' matches " + canonical_json(values) +
                              " of a task of '" + d.needs[0] + "'");
          ok = false;
          continue;
        }
        for (std::size_t m : it->second) {
          up.keys.push_back(wf_.tasks[m].key);
          up.names.push_back(d.needs[k]);
        }
      }
      if (!ok) continue;
      add_for_points(d, di, up, -1);
      if (problems_.full()) return;
    }
  }
};

}  // namespace

void expand(ParsedWorkflow& pw, const StageRegistry& registry, Workflow& wf, Problems& problems) {
  Expander(pw, registry, wf, problems).run();
}

}  // namespace dpiflow::wf
