// parse_workflow / load_workflow: the top level of a workflow file and its task declarations. Expansion into
// tasks is in expand.cpp; the reference of every key is docs/workflow.md.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>

#include "engine/core/registry.hpp"
#include "engine/core/units.hpp"
#include "engine/workflow.hpp"
#include "engine/workflow/decl.hpp"
#include "engine/workflow/yaml_load.hpp"

namespace dpiflow {
namespace {

using wf::Entry;
using wf::Node;
using wf::NodeP;
using wf::Problems;

const std::vector<std::string> kTopKeys = {"campaign",  "store", "description", "executor",
                                           "materials", "sets",  "tasks"};
const std::vector<std::string> kTaskKeys = {"stage",    "params",     "sweep",      "needs",
                                            "group_by", "match",      "executor",   "retries",
                                            "timeout",  "min_inputs", "description"};

bool valid_name(const std::string& s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

// Split dotted keys in parameter mappings: tasks.<name>.params..., materials.<name>..., sets.<name>...
bool split_here(const std::string& where) {
  if (where.rfind("materials.", 0) == 0 || where.rfind("sets.", 0) == 0) return true;
  if (where.rfind("tasks.", 0) != 0) return false;
  const auto dot = where.find('.', 6);
  if (dot == std::string::npos) return false;
  const std::string rest = where.substr(dot + 1);
  return rest == "params" || rest.rfind("params.", 0) == 0 || rest.rfind("params[", 0) == 0;
}

void key_problem(Problems& problems, const Entry& e, const std::string& msg) {
  Diagnostic d;
  if (e.value->file) d.file = *e.value->file;
  d.line = e.line;
  d.column = e.column;
  d.path = e.value->where;
  d.message = msg;
  problems.add(std::move(d));
}

void unknown_keys(Problems& problems, const Node& map, const std::vector<std::string>& known,
                  const std::string& what) {
  for (const auto& e : map.map) {
    if (std::find(known.begin(), known.end(), e.key) != known.end()) continue;
    std::string msg = "unknown key '" + e.key + "' in " + what;
    const std::string h = nearest(e.key, known);
    if (!h.empty())
      msg += " (did you mean '" + h + "'?)";
    else {
      msg += " (known:";
      for (const auto& k : known) msg += " " + k;
      msg += ")";
    }
    key_problem(problems, e, msg);
  }
}

std::optional<std::string> scalar_string(const Node& n, Problems& problems, const std::string& what) {
  if (n.kind == Node::Kind::Scalar && !n.text.empty()) return n.text;
  problems.add(&n, n.where, what + ": expected a string, got " + n.describe());
  return std::nullopt;
}

std::vector<std::string> string_or_list(const Node& n, Problems& problems, const std::string& what) {
  std::vector<std::string> out;
  if (n.kind == Node::Kind::Scalar) {
    out.push_back(n.text);
  } else if (n.is_seq() && !n.seq.empty()) {
    for (const auto& c : n.seq)
      if (auto s = scalar_string(*c, problems, what)) out.push_back(*s);
  } else {
    problems.add(&n, n.where, what + ": expected a name or a list of names, got " + n.describe());
  }
  return out;
}

std::optional<long long> int_value(const Node& n, Problems& problems, const std::string& what,
                                   long long min) {
  if (n.kind == Node::Kind::Scalar) {
    auto j = wf::scalar_json(n.text, n.quoted);
    if (j.is_number_integer()) {
      const long long v = j.get<long long>();
      if (v >= min) return v;
      problems.add(&n, n.where, what + " must be at least " + std::to_string(min) + ", got " + n.text);
      return std::nullopt;
    }
  }
  problems.add(&n, n.where, what + ": expected an integer, got " + n.describe());
  return std::nullopt;
}

// ---- executor: `local` or {type: slurm, partition: ..., ...} (docs/workflow.md "Executor") ----------------

const std::vector<std::string> kExecutorTypes = {"local", "inline", "slurm"};
const std::vector<std::string> kExecutorKeys = {
    "type",       "partition",      "account",           "time",
    "mem",        "cpus_per_task",  "max_running",       "pack",
    "array_size", "sbatch_options", "retry_time_factor", "retry_mem_factor"};

// `type` (or the scalar form): one of kExecutorTypes, else a problem at n.
std::optional<std::string> executor_type(const Node& n, Problems& problems, const std::string& what) {
  if (n.kind != Node::Kind::Scalar || n.text.empty()) {
    problems.add(&n, n.where, what + ": expected one of local, inline, slurm, got " + n.describe());
    return std::nullopt;
  }
  if (std::find(kExecutorTypes.begin(), kExecutorTypes.end(), n.text) != kExecutorTypes.end()) return n.text;
  const std::string h = nearest(n.text, kExecutorTypes);
  problems.add(&n, n.where,
               what + " '" + n.text + "' is not one of: local inline slurm" +
                   (h.empty() ? "" : " (did you mean '" + h + "'?)"));
  return std::nullopt;
}

std::optional<int> int_field(const Node& n, Problems& problems, const std::string& what, int min) {
  auto v = int_value(n, problems, what, min);
  if (!v) return std::nullopt;
  if (*v > std::numeric_limits<int>::max()) {
    problems.add(&n, n.where, what + " is too large, got " + n.text);
    return std::nullopt;
  }
  return static_cast<int>(*v);
}

std::optional<double> factor_field(const Node& n, Problems& problems, const std::string& what) {
  if (n.kind == Node::Kind::Scalar) {
    const Json j = wf::scalar_json(n.text, n.quoted);
    if (j.is_number()) {
      const double v = j.get<double>();
      if (std::isfinite(v) && v >= 1) return v;
      problems.add(&n, n.where, what + " must be at least 1, got " + n.text);
      return std::nullopt;
    }
  }
  problems.add(&n, n.where, what + ": expected a number (at least 1), got " + n.describe());
  return std::nullopt;
}

// A memory size in MB: NUMBER [K|M|G|T][B|iB], case-insensitive, binary multiples as Slurm's --mem takes them
// (1 GB = 1024 MB, 1 KB = 1/1024 MB); a bare number is MB.
std::optional<double> size_mb(const std::string& text) {
  const auto first = text.find_first_not_of(' ');
  if (first == std::string::npos || text.find_first_of("xX") != std::string::npos ||
      !(std::isdigit(static_cast<unsigned char>(text[first])) || text[first] == '.' || text[first] == '-' ||
        text[first] == '+'))
    return std::nullopt;  // no hexadecimal, inf or nan
  const char* begin = text.c_str() + first;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end == begin || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  std::string unit(end);
  while (!unit.empty() && unit.front() == ' ') unit.erase(unit.begin());
  while (!unit.empty() && unit.back() == ' ') unit.pop_back();
  for (auto& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (unit.empty()) return v;
  double f = 0;
  switch (unit[0]) {
    case 'K':
      f = 1.0 / 1024;
      break;
    case 'M':
      f = 1;
      break;
    case 'G':
      f = 1024;
      break;
    case 'T':
      f = 1024.0 * 1024;
      break;
    default:
      return std::nullopt;
  }
  const std::string rest = unit.substr(1);
  if (!rest.empty() && rest != "B" && rest != "IB") return std::nullopt;
  return v * f;
}

// Fills out.executor and out.slurm from `executor:` (scalar or mapping form); false if there were problems.
// `what` names the executor in messages ("the executor of task 'a'").
bool parse_executor(const Node& n, Problems& problems, const std::string& what, ExecPolicy& out) {
  const std::size_t before = problems.total();
  if (n.kind == Node::Kind::Scalar) {
    if (auto s = executor_type(n, problems, "executor")) out.executor = *s;
    return problems.total() == before;
  }
  if (!n.is_map()) {
    problems.add(
        &n, n.where,
        "executor: expected local, inline, slurm or a mapping {type: slurm, ...}, got " + n.describe());
    return false;
  }
  unknown_keys(problems, n, kExecutorKeys, what);
  std::optional<std::string> type;
  if (const Entry* t = n.find("type"))
    type = executor_type(*t->value, problems, "executor type");
  else
    problems.add(&n, n.where, "executor: the mapping form needs `type:` (local, inline or slurm)");
  SlurmPolicy sp;
  for (const auto& e : n.map) {
    if (e.key == "type" ||
        std::find(kExecutorKeys.begin(), kExecutorKeys.end(), e.key) == kExecutorKeys.end())
      continue;
    const Node& v = *e.value;
    if (type && *type != "slurm")
      key_problem(problems, e,
                  e.key + " applies to executor type slurm only (this executor is '" + *type + "')");
    if (e.key == "partition" || e.key == "account") {
      if (auto s = scalar_string(v, problems, e.key)) (e.key == "partition" ? sp.partition : sp.account) = *s;
    } else if (e.key == "time") {
      std::string err;
      auto t = wf::quantity_of(v, "s", &err);
      if (!t)
        problems.add(
            &v, v.where,
            "time: " + (err.empty() ? "expected a duration such as '2 h', got " + v.describe() : err));
      else if (!(*t > 0))
        problems.add(&v, v.where, "time must be positive, got " + v.describe());
      else
        sp.time_s = *t;
    } else if (e.key == "mem") {
      std::optional<double> mb;
      if (v.kind == Node::Kind::Scalar) mb = size_mb(v.text);
      if (!mb)
        problems.add(&v, v.where,
                     "mem: expected a size such as '4 GB', '512 MB' or '4G' (a bare number is MB), got " +
                         v.describe());
      else if (!(*mb > 0))
        problems.add(&v, v.where, "mem must be positive, got " + v.describe());
      else
        sp.mem_mb = *mb;
    } else if (e.key == "cpus_per_task") {
      if (auto i = int_field(v, problems, e.key, 1)) sp.cpus_per_task = *i;
    } else if (e.key == "max_running") {
      if (auto i = int_field(v, problems, e.key, 0)) sp.max_running = *i;
    } else if (e.key == "pack") {
      if (auto i = int_field(v, problems, e.key, 1)) sp.pack = *i;
    } else if (e.key == "array_size") {
      if (auto i = int_field(v, problems, e.key, 1)) sp.array_size = *i;
    } else if (e.key == "sbatch_options") {
      if (!v.is_seq()) {
        problems.add(&v, v.where, "sbatch_options: expected a list of strings, got " + v.describe());
      } else {
        for (const auto& c : v.seq)
          if (auto s = scalar_string(*c, problems, "sbatch_options")) sp.sbatch_options.push_back(*s);
      }
    } else if (e.key == "retry_time_factor") {
      if (auto f = factor_field(v, problems, e.key)) sp.retry_time_factor = *f;
    } else if (e.key == "retry_mem_factor") {
      if (auto f = factor_field(v, problems, e.key)) sp.retry_mem_factor = *f;
    }
  }
  if (problems.total() != before || !type) return false;
  out.executor = *type;
  out.slurm = std::move(sp);
  return true;
}

void parse_task(wf::ParsedWorkflow& pw, const Entry& te, const StageRegistry& registry,
                const ExecPolicy& default_policy, Problems& problems) {
  wf::TaskDecl d;
  d.name = te.key;
  d.node = te.value;
  d.entry = &te;
  const Node& t = *te.value;
  if (!valid_name(d.name) || d.name.find('.') != std::string::npos) {
    key_problem(problems, te, "task name '" + d.name + "' may contain only letters, digits, '_' and '-'");
    d.ok = false;
  }
  if (!t.is_map()) {
    problems.add(&t, t.where, "a task is a mapping with at least `stage:`, got " + t.describe());
    d.ok = false;
    pw.decls.push_back(std::move(d));
    return;
  }
  unknown_keys(problems, t, kTaskKeys, "task '" + d.name + "'");
  const Entry* stage = t.find("stage");
  if (!stage) {
    problems.add(&t, t.where, "task '" + d.name + "' has no `stage:`");
    d.ok = false;
  } else if (auto s = scalar_string(*stage->value, problems, "stage")) {
    d.spec = registry.find(*s);
    if (!d.spec) {
      std::string msg = "unknown stage '" + *s + "'";
      const std::string h = registry.suggest(*s);
      if (!h.empty())
        msg += " (did you mean '" + h + "'?)";
      else {
        msg += " (known:";
        for (const auto& n : registry.names()) msg += " " + n;
        msg += ")";
      }
      problems.add(stage->value.get(), stage->value->where, msg);
      d.ok = false;
    }
  } else {
    d.ok = false;
  }
  if (d.spec) {
    auto& sch = pw.schemas[d.spec->name];
    if (!sch) sch = std::make_unique<wf::Schema>(*d.spec);
    d.schema = sch.get();
  }
  if (const Entry* p = t.find("params")) {
    if (p->value->is_map() || p->value->kind == Node::Kind::Null)
      d.params = p->value;
    else {
      problems.add(p->value.get(), p->value->where,
                   "params: expected a mapping, got " + p->value->describe());
      d.ok = false;
    }
  }
  if (const Entry* s = t.find("sweep")) {
    if (d.schema) d.sweep = wf::parse_sweep(s->value, *d.schema, problems);
  } else {
    d.sweep.points.emplace_back();
  }
  if (const Entry* n = t.find("needs")) {
    if (n->value->kind == Node::Kind::Scalar) {
      d.needs.push_back(n->value->text);
      d.needs_nodes.push_back(n->value);
    } else if (n->value->is_seq() && !n->value->seq.empty()) {
      for (const auto& c : n->value->seq)
        if (auto s = scalar_string(*c, problems, "needs")) {
          d.needs.push_back(*s);
          d.needs_nodes.push_back(c);
        } else {
          d.ok = false;
        }
    } else {
      problems.add(n->value.get(), n->value->where,
                   "needs: expected a task name or a list of task names, got " + n->value->describe());
      d.ok = false;
    }
  }
  if (const Entry* g = t.find("group_by")) {
    d.group_by = string_or_list(*g->value, problems, "group_by");
    d.group_by_node = g->value;
    if (d.group_by.empty()) d.ok = false;
  }
  if (const Entry* m = t.find("match")) {
    d.match = string_or_list(*m->value, problems, "match");
    d.match_node = m->value;
    if (d.match.empty()) d.ok = false;
  }
  if (d.group_by_node && d.match_node) {
    problems.add(d.match_node.get(), d.match_node->where,
                 "a task takes either `group_by` (fan-in) or `match` (pairing), not both");
    d.ok = false;
  }
  if ((d.group_by_node || d.match_node) && d.needs.empty()) {
    const auto& at = d.group_by_node ? d.group_by_node : d.match_node;
    problems.add(at.get(), at->where,
                 std::string(d.group_by_node ? "group_by" : "match") + " without `needs`");
    d.ok = false;
  }
  if (d.match_node && d.needs.size() < 2) {
    problems.add(
        d.match_node.get(), d.match_node->where,
        "match pairs the tasks of the first entry of `needs` with those of the others: list at least two");
    d.ok = false;
  }
  d.policy.executor = default_policy.executor;
  d.policy.slurm = default_policy.slurm;
  if (const Entry* e = t.find("executor")) {
    // the task's own executor replaces the campaign's as a whole (type and every Slurm option)
    ExecPolicy own;
    if (parse_executor(*e->value, problems, "the executor of task '" + d.name + "'", own)) {
      d.policy.executor = own.executor;
      d.policy.slurm = own.slurm;
    }
  }
  if (const Entry* r = t.find("retries"))
    if (auto v = int_value(*r->value, problems, "retries", 0)) d.policy.retries = static_cast<int>(*v);
  if (const Entry* to = t.find("timeout")) {
    std::string err;
    auto v = wf::quantity_of(*to->value, "s", &err);
    if (!v)
      problems.add(
          to->value.get(), to->value->where,
          "timeout: " +
              (err.empty() ? "expected a duration such as '30 min', got " + to->value->describe() : err));
    else if (*v < 0)
      problems.add(to->value.get(), to->value->where, "timeout must not be negative");
    else
      d.policy.timeout_s = *v;
  }
  if (const Entry* mi = t.find("min_inputs")) {
    if (!d.group_by_node)
      problems.add(mi->value.get(), mi->value->where,
                   "min_inputs applies to fan-in tasks (with `group_by`) only");
    if (auto v = int_value(*mi->value, problems, "min_inputs", 1)) d.min_inputs = static_cast<int>(*v);
  }
  pw.decls.push_back(std::move(d));
}

// Kahn's algorithm, ties broken by file order. Reports unknown needs and cycles.
void order_tasks(wf::ParsedWorkflow& pw, Problems& problems) {
  std::map<std::string, std::size_t> by_name;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < pw.decls.size(); ++i) {
    by_name[pw.decls[i].name] = i;
    names.push_back(pw.decls[i].name);
  }
  const std::size_t n = pw.decls.size();
  std::vector<std::vector<std::size_t>> deps(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& d = pw.decls[i];
    for (std::size_t k = 0; k < d.needs.size(); ++k) {
      auto it = by_name.find(d.needs[k]);
      if (it == by_name.end()) {
        std::string msg = "needs '" + d.needs[k] + "', which is not a task of this workflow";
        const std::string h = nearest(d.needs[k], names);
        if (!h.empty()) msg += " (did you mean '" + h + "'?)";
        problems.add(d.needs_nodes[k].get(), d.needs_nodes[k]->where, msg);
        d.ok = false;
      } else if (std::find(deps[i].begin(), deps[i].end(), it->second) != deps[i].end()) {
        problems.add(d.needs_nodes[k].get(), d.needs_nodes[k]->where, "'" + d.needs[k] + "' is listed twice");
        d.ok = false;
      } else {
        deps[i].push_back(it->second);
      }
    }
  }
  std::vector<int> state(n, 0);  // 0 new, 1 on stack, 2 done
  std::vector<std::size_t> stack;
  std::function<void(std::size_t)> visit = [&](std::size_t i) {
    if (state[i] == 2) return;
    if (state[i] == 1) {
      auto from = std::find(stack.begin(), stack.end(), i);
      std::string cycle;
      for (auto it = from; it != stack.end(); ++it) cycle += pw.decls[*it].name + " -> ";
      cycle += pw.decls[i].name;
      const auto& d = pw.decls[stack.back()];
      std::size_t k = 0;
      while (k < d.needs.size() && d.needs[k] != pw.decls[i].name) ++k;
      const Node* at = k < d.needs_nodes.size() ? d.needs_nodes[k].get() : d.node.get();
      problems.add(at, at->where, "dependency cycle: " + cycle);
      for (auto it = from; it != stack.end(); ++it) pw.decls[*it].ok = false;
      return;
    }
    state[i] = 1;
    stack.push_back(i);
    for (std::size_t j : deps[i]) visit(j);
    stack.pop_back();
    state[i] = 2;
    pw.order.push_back(i);
  };
  for (std::size_t i = 0; i < n; ++i) visit(i);
}

}  // namespace

Workflow parse_workflow(const std::string& yaml_text, const std::string& file_label,
                        const StageRegistry& registry) {
  Problems problems;
  auto file = std::make_shared<const std::string>(file_label);
  const YAML::Node doc = wf::load_yaml_text(yaml_text, file_label);
  wf::ParsedWorkflow pw;
  pw.file = file;
  wf::BuildOptions opt;
  opt.split_at = split_here;
  pw.root = wf::from_yaml(doc, file, "", opt, problems);
  const Node& root = *pw.root;
  Workflow out;
  out.file = file_label;
  if (!root.is_map()) {
    Diagnostic d;
    d.file = file_label;
    d.line = root.line ? root.line : 1;
    d.column = root.column ? root.column : 1;
    d.message = "a workflow file is a mapping with `campaign:` and `tasks:`, got " + root.describe();
    throw InputError({d});
  }
  unknown_keys(problems, root, kTopKeys, "the workflow");
  if (const Entry* c = root.find("campaign")) {
    if (auto s = scalar_string(*c->value, problems, "campaign")) {
      if (!valid_name(*s))
        problems.add(c->value.get(), "campaign",
                     "a campaign name may contain only letters, digits, '_', '-' and '.', got '" + *s + "'");
      out.campaign = *s;
    }
  } else {
    problems.add(&root, "campaign", "missing `campaign:` (the campaign's name)");
  }
  std::string store =
      "results/" + (out.campaign.empty() ? std::string("campaign") : out.campaign) + ".sqlite";
  if (const Entry* s = root.find("store"))
    if (auto v = scalar_string(*s->value, problems, "store")) store = *v;
  {
    std::filesystem::path p(store);
    if (p.is_relative()) p = std::filesystem::path(file_label).parent_path() / p;
    out.store_path = p.lexically_normal().string();
  }
  if (const Entry* d = root.find("description"))
    if (!d->value->is_scalar()) problems.add(d->value.get(), "description", "description: expected a string");
  for (const char* block : {"materials", "sets"}) {
    const Entry* e = root.find(block);
    if (!e) continue;
    if (!e->value->is_map()) {
      problems.add(e->value.get(), block, std::string(block) + ": expected a mapping of name: {parameters}");
      continue;
    }
    for (const auto& m : e->value->map)
      if (!m.value->is_map())
        problems.add(m.value.get(), m.value->where,
                     std::string(block == std::string("materials") ? "material" : "parameter set") + " '" +
                         m.key + "' must be a mapping of parameters, got " + m.value->describe());
    (block == std::string("materials") ? pw.named.materials : pw.named.sets) = e->value;
  }
  ExecPolicy default_policy;  // executor and slurm only: retries and timeout are per task
  if (const Entry* e = root.find("executor"))
    parse_executor(*e->value, problems, "the workflow's executor", default_policy);
  const Entry* tasks = root.find("tasks");
  if (!tasks) {
    problems.add(&root, "tasks", "missing `tasks:` (a mapping of task name: {stage: ..., ...})");
  } else if (!tasks->value->is_map() || tasks->value->map.empty()) {
    problems.add(tasks->value.get(), "tasks",
                 "tasks: expected a non-empty mapping of task name: {stage: ...}");
  } else {
    for (const auto& te : tasks->value->map) {
      parse_task(pw, te, registry, default_policy, problems);
      out.task_names.push_back(te.key);
    }
  }
  order_tasks(pw, problems);
  wf::expand(pw, registry, out, problems);
  if (!problems.empty()) throw InputError(problems.take());
  return out;
}

Workflow load_workflow(const std::string& path, const StageRegistry& registry) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Diagnostic d;
    d.file = path;
    d.message = "cannot read the workflow file: " + std::string(std::strerror(errno));
    throw InputError({d});
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_workflow(ss.str(), path, registry);
}

Json canonical_params(const StageSpec& spec, const YAML::Node& params, const std::string& file,
                      const std::string& path_prefix, const Json& named_sets,
                      std::vector<Diagnostic>& problems) {
  Problems sink;
  auto fp = std::make_shared<const std::string>(file);
  wf::BuildOptions opt;
  opt.split_dots = true;
  NodeP tree = wf::from_yaml(params, fp, path_prefix, opt, sink);
  wf::NamedSets named;
  if (named_sets.is_object()) {
    if (named_sets.contains("materials"))
      named.materials = wf::from_json(named_sets["materials"], fp, 0, 0, "materials");
    if (named_sets.contains("sets")) named.sets = wf::from_json(named_sets["sets"], fp, 0, 0, "sets");
  }
  wf::Schema schema(spec);
  wf::CanonContext ctx;
  ctx.file = fp;
  ctx.prefix = path_prefix;
  ctx.anchor = tree.get();
  ctx.named = &named;
  Json out = wf::canonicalize(schema, tree, ctx, sink);
  for (auto& d : sink.take()) problems.push_back(std::move(d));
  return out;
}

}  // namespace dpiflow
