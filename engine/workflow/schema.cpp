#include "engine/workflow/schema.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

#include "engine/core/registry.hpp"
#include "engine/core/units.hpp"
#include "engine/workflow/canonical_json.hpp"

namespace dpiflow::wf {

// ---- Schema -----------------------------------------------------------------------------------------------
Schema::Schema(const StageSpec& spec) : spec_(&spec) {
  children_[""];
  for (std::size_t i = 0; i < spec.params.size(); ++i) {
    const std::string& path = spec.params[i].path;
    if (!index_.emplace(path, static_cast<int>(i)).second)
      throw std::logic_error("stage '" + spec.name + "' declares parameter '" + path + "' twice");
    paths_.push_back(path);
    auto segs = split_path(path);
    std::string group;
    for (std::size_t s = 0; s < segs.size(); ++s) {
      auto& kids = children_[group];
      if (std::find(kids.begin(), kids.end(), segs[s]) == kids.end()) kids.push_back(segs[s]);
      group = group.empty() ? segs[s] : group + "." + segs[s];
    }
  }
  for (const auto& p : spec.params) {
    Problems local;
    defaults_.push_back(default_value(p, local));
    if (!local.empty())
      throw std::logic_error("stage '" + spec.name + "': invalid default of '" + p.path +
                             "': " + local.take().front().message);
  }
}

NodeP Schema::preset(const std::string& block, const std::string& name) const {
  const std::string k = block + '\n' + name;
  if (auto it = presets_.find(k); it != presets_.end()) return it->second;
  const Json& p = spec_->presets;
  NodeP n;
  if (p.is_object() && p.contains(block) && p[block].is_object() && p[block].contains(name))
    n = from_json(p[block][name], nullptr, 0, 0, "");
  presets_.emplace(k, n);
  return n;
}

NodeP Schema::filtered(const NodeP& n, const std::string& group) const {
  if (!n || !n->is_map() || spec_->open_params) return n;
  auto out = std::make_shared<Node>(*n);
  out->map.clear();
  for (const Entry& e : n->map) {
    const std::string path = group.empty() ? e.key : group + "." + e.key;
    if (e.key == "material" || e.key == "use" || find(path) >= 0 || inside_object(path)) {
      out->map.push_back(e);
    } else if (is_group(path)) {
      Entry f = e;
      f.value = filtered(e.value, path);
      out->map.push_back(std::move(f));
    }
    // else: a property this stage does not take at `group`; dropped
  }
  return out;
}

NodeP Schema::preset_at(const std::string& block, const std::string& name, const std::string& group) const {
  const std::string k = block + '\n' + name + '\n' + group;
  if (auto it = presets_at_.find(k); it != presets_at_.end()) return it->second;
  NodeP n = filtered(preset(block, name), group);
  presets_at_.emplace(k, n);
  return n;
}

int Schema::find(const std::string& path) const {
  auto it = index_.find(path);
  return it == index_.end() ? -1 : it->second;
}

bool Schema::is_group(const std::string& path) const {
  return children_.count(path) > 0;
}

bool Schema::inside_object(const std::string& path) const {
  for (std::size_t dot = path.find('.'); dot != std::string::npos; dot = path.find('.', dot + 1)) {
    const int i = find(path.substr(0, dot));
    if (i >= 0 && param(i).type == ParamType::Object) return true;
  }
  return false;
}

const std::vector<std::string>& Schema::children(const std::string& group) const {
  static const std::vector<std::string> none;
  auto it = children_.find(group);
  return it == children_.end() ? none : it->second;
}

bool Schema::settable(const std::string& path) const {
  if (find(path) >= 0 || inside_object(path) || spec_->open_params) return true;
  const auto dot = path.rfind('.');
  const std::string last = dot == std::string::npos ? path : path.substr(dot + 1);
  const std::string group = dot == std::string::npos ? "" : path.substr(0, dot);
  return (last == "material" || last == "use") && is_group(group);
}

std::string Schema::hint(const std::string& path) const {
  std::string h = nearest(path, paths_);
  if (h.empty()) {
    const auto dot = path.rfind('.');
    const std::string group = dot == std::string::npos ? "" : path.substr(0, dot);
    const std::string last = dot == std::string::npos ? path : path.substr(dot + 1);
    const std::string n = nearest(last, children(group));
    if (!n.empty()) h = group.empty() ? n : group + "." + n;
  }
  return h.empty() ? "" : " (did you mean '" + h + "'?)";
}

// ---- one value against one declaration --------------------------------------------------------------------
namespace {

std::string unit_text(const ParamSpec& p) {
  return p.display_unit.empty() ? p.unit : p.display_unit;
}

std::string type_text(const ParamSpec& p) {
  std::string u = unit_text(p);
  switch (p.type) {
    case ParamType::Number:
      return u.empty() ? "a number" : "a number with a unit (" + u + ")";
    case ParamType::Integer:
      return "an integer";
    case ParamType::Bool:
      return "true or false";
    case ParamType::String:
      return "a string";
    case ParamType::NumberList:
      return u.empty() ? "a list of numbers" : "a list of numbers with units (" + u + ")";
    case ParamType::StringList:
      return "a list of strings";
    case ParamType::Object:
      return "a mapping";
  }
  return "?";
}

bool is_bare_number(const std::string& text) {
  double v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  while (b < e && *b == ' ') ++b;
  while (e > b && e[-1] == ' ') --e;
  if (b < e && *b == '+') ++b;
  auto [ptr, ec] = std::from_chars(b, e, v);
  return ec == std::errc() && ptr == e;
}

// A number (SI) from a node, or nullopt with *err. *bare tells whether no unit was written.
std::optional<double> number_of(const Node& n, const std::string& unit, bool* bare, std::string* err) {
  *bare = false;
  if (n.kind == Node::Kind::Scalar) {
    *bare = is_bare_number(n.text);
    return parse_quantity(n.text, unit, err);
  }
  if (n.kind == Node::Kind::Value) {
    if (n.value.is_number()) {
      *bare = true;
      const double v = n.value.get<double>();
      if (!std::isfinite(v)) {
        *err = "not a finite number";
        return std::nullopt;
      }
      return v;
    }
    if (n.value.is_string()) return parse_quantity(n.value.get<std::string>(), unit, err);
  }
  *err = "";
  return std::nullopt;
}

bool range_ok(const ParamSpec& p, double v, bool bare, const Node& n, const std::string& path,
              Problems& problems) {
  // compared as canonical values: "1.5707963267949" is pi/2 to 15 digits, and so inside [0, pi/2]
  const double cv = canonical_double(v);
  const bool low = p.min && cv < canonical_double(*p.min);
  const bool high = p.max && cv > canonical_double(*p.max);
  if (!low && !high) return true;
  const std::string u = unit_text(p);
  std::string msg = p.path + " " + format_quantity(v, u);
  if (p.min && p.max)
    msg += " is outside [" + format_quantity(*p.min, u) + ", " + format_quantity(*p.max, u) + "]";
  else if (low)
    msg += " is below the minimum " + format_quantity(*p.min, u);
  else
    msg += " is above the maximum " + format_quantity(*p.max, u);
  if (p.unit == "rad" && bare) {
    const double as_deg = v * std::numbers::pi / 180;
    if ((!p.min || as_deg >= *p.min) && (!p.max || as_deg <= *p.max)) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", v);
      msg += "; bare numbers are SI (rad); did you mean '" + std::string(buf) + " deg'?";
    }
  }
  problems.add(&n, path, msg);
  return false;
}

Json convert_number(const ParamSpec& p, const Node& n, const std::string& path, Problems& problems) {
  bool bare = false;
  std::string err;
  auto v = number_of(n, p.unit, &bare, &err);
  if (!v) {
    problems.add(&n, path, err.empty() ? "expected " + type_text(p) + ", got " + n.describe() : err);
    return nullptr;
  }
  if (!range_ok(p, *v, bare, n, path, problems)) return nullptr;
  return canonical_double(*v);
}

std::optional<std::string> string_of(const Node& n) {
  if (n.kind == Node::Kind::Scalar) return n.text;
  if (n.kind == Node::Kind::Value && n.value.is_string()) return n.value.get<std::string>();
  return std::nullopt;
}

Json convert_string(const ParamSpec& p, const Node& n, const std::string& path, Problems& problems) {
  auto s = string_of(n);
  if (!s) {
    problems.add(&n, path, "expected a string, got " + n.describe());
    return nullptr;
  }
  if (!p.choices.empty() && std::find(p.choices.begin(), p.choices.end(), *s) == p.choices.end()) {
    std::string msg = "'" + *s + "' is not one of:";
    for (const auto& c : p.choices) msg += " " + c;
    const std::string h = nearest(*s, p.choices);
    if (!h.empty()) msg += " (did you mean '" + h + "'?)";
    problems.add(&n, path, msg);
    return nullptr;
  }
  return *s;
}

Json convert_integer(const ParamSpec& p, const Node& n, const std::string& path, Problems& problems) {
  std::optional<std::int64_t> v;
  if (n.kind == Node::Kind::Scalar) {
    std::int64_t i = 0;
    const char* b = n.text.data();
    const char* e = b + n.text.size();
    if (b < e && *b == '+') ++b;
    auto [ptr, ec] = std::from_chars(b, e, i);
    if (ec == std::errc() && ptr == e) v = i;
  } else if (n.kind == Node::Kind::Value) {
    if (n.value.is_number_integer())
      v = n.value.get<std::int64_t>();
    else if (n.value.is_number_float()) {
      const double d = n.value.get<double>();
      if (std::isfinite(d) && d == std::floor(d) && std::abs(d) < 9e15) v = static_cast<std::int64_t>(d);
    }
  }
  if (!v) {
    problems.add(&n, path, "expected an integer, got " + n.describe());
    return nullptr;
  }
  if (!range_ok(p, static_cast<double>(*v), false, n, path, problems)) return nullptr;
  return *v;
}

Json convert_bool(const Node& n, const std::string& path, Problems& problems) {
  if (n.kind == Node::Kind::Value && n.value.is_boolean()) return n.value;
  if (n.kind == Node::Kind::Scalar && !n.quoted) {
    static const std::set<std::string> yes = {"true", "True", "TRUE", "yes", "Yes", "YES", "on", "On", "ON"};
    static const std::set<std::string> no = {"false", "False", "FALSE", "no", "No",
                                             "NO",    "off",   "Off",   "OFF"};
    if (yes.count(n.text)) return true;
    if (no.count(n.text)) return false;
  }
  problems.add(&n, path, "expected true or false, got " + n.describe());
  return nullptr;
}

}  // namespace

Json convert_param(const ParamSpec& p, const Node& n, const std::string& path, Problems& problems) {
  switch (p.type) {
    case ParamType::Number:
      return convert_number(p, n, path, problems);
    case ParamType::Integer:
      return convert_integer(p, n, path, problems);
    case ParamType::Bool:
      return convert_bool(n, path, problems);
    case ParamType::String:
      return convert_string(p, n, path, problems);
    case ParamType::NumberList:
    case ParamType::StringList: {
      if (!n.is_seq()) {
        problems.add(&n, path, "expected " + type_text(p) + ", got " + n.describe());
        return nullptr;
      }
      Json out = Json::array();
      bool ok = true;
      for (std::size_t i = 0; i < n.seq.size(); ++i) {
        const std::string ep = path + "[" + std::to_string(i) + "]";
        Json v = p.type == ParamType::NumberList ? convert_number(p, *n.seq[i], ep, problems)
                                                 : convert_string(p, *n.seq[i], ep, problems);
        if (v.is_null())
          ok = false;
        else
          out.push_back(std::move(v));
      }
      return ok ? out : Json();
    }
    case ParamType::Object: {
      if (!n.is_map() && !n.is_seq()) {
        problems.add(&n, path, "expected a mapping or a list, got " + n.describe());
        return nullptr;
      }
      return to_json(n);
    }
  }
  return nullptr;
}

std::optional<double> quantity_of(const Node& n, const std::string& si_unit, std::string* error) {
  bool bare = false;
  return number_of(n, si_unit, &bare, error);
}

Json default_value(const ParamSpec& p, Problems& problems) {
  if (p.default_value.is_null()) return nullptr;
  auto node = from_json(p.default_value, nullptr, 0, 0, "");
  return convert_param(p, *node, p.path + " (default)", problems);
}

// ---- presets, walk, defaults, hooks -----------------------------------------------------------------------
namespace {

void set_json(Json& out, const std::string& dotted, Json v) {
  Json* cur = &out;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = dotted.find('.', start);
    const std::string seg = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (dot == std::string::npos) {
      (*cur)[seg] = std::move(v);
      return;
    }
    Json& next = (*cur)[seg];
    if (!next.is_object()) next = Json::object();
    cur = &next;
    start = dot + 1;
  }
}

class Canonicalizer {
 public:
  Canonicalizer(const Schema& s, const CanonContext& c, Problems& p) : schema_(s), ctx_(c), problems_(p) {}

  Json run(const NodeP& params) {
    NodeP root = params;
    if (!root || root->kind == Node::Kind::Null) {
      auto empty = std::make_shared<Node>();
      empty->kind = Node::Kind::Map;
      root = empty;
    }
    if (!root->is_map()) {
      problems_.add(root.get(), ctx_.prefix, "expected a mapping of parameters, got " + root->describe());
      return Json::object();
    }
    const std::size_t before = problems_.total();
    std::vector<std::pair<std::string, std::string>> stack;
    root_ = resolve(root, "", stack);
    have_.assign(schema_.size(), 0);
    Json out = Json::object();
    walk(*root_, "", out);
    const auto& spec = schema_.spec();
    for (std::size_t i = 0; i < schema_.size(); ++i) {
      if (have_[i]) continue;
      const ParamSpec& p = spec.params[i];
      if (p.default_value.is_null()) {
        problems_.add(ctx_.anchor, join(p.path),
                      "missing required parameter '" + p.path + "' (" + type_text(p) + ")", true);
        continue;
      }
      set_json(out, p.path, schema_.default_of(static_cast<int>(i)));
    }
    if (problems_.total() > before) return out;  // hooks see complete, valid parameters only
    if (spec.normalize) {
      std::vector<Diagnostic> diags;
      try {
        out = spec.normalize(out, diags);
      } catch (const std::exception& e) {
        diags.push_back({"", 0, 0, "", std::string("invalid parameters: ") + e.what()});
      }
      report(diags);
    }
    canonicalize_numbers(out);
    if (spec.check) {
      std::vector<Diagnostic> diags;
      try {
        spec.check(out, diags);
      } catch (const std::exception& e) {
        diags.push_back({"", 0, 0, "", std::string("invalid parameters: ") + e.what()});
      }
      report(diags);
    }
    return out;
  }

 private:
  const Schema& schema_;
  const CanonContext& ctx_;
  Problems& problems_;
  NodeP root_;
  std::vector<char> have_;

  std::string join(const std::string& rel) const {
    if (rel.empty()) return ctx_.prefix;
    return ctx_.prefix.empty() ? rel : ctx_.prefix + "." + rel;
  }

  void report(const std::vector<Diagnostic>& diags) {
    for (auto d : diags) {
      if (d.file.empty()) {
        // locate the value the path names (or the deepest part of it that was written somewhere)
        bool exact = false;
        const Node* at = d.path.empty() ? nullptr : locate_path(root_.get(), d.path, &exact);
        if (!at || at->line == 0) at = ctx_.anchor;
        if (at) {
          if (at->file) d.file = *at->file;
          d.line = at->line;
          d.column = at->column;
        } else if (ctx_.file) {
          d.file = *ctx_.file;
        }
        d.path = (exact && !at->where.empty()) ? at->where : join(d.path);
      }
      if (ctx_.describe_point) d.message += ctx_.describe_point();
      problems_.add(std::move(d));
    }
  }

  // `material:` and `use:` inside any object of the parameter tree (not inside declared parameters).
  NodeP resolve(const NodeP& node, const std::string& group,
                std::vector<std::pair<std::string, std::string>>& stack) {
    if (!node || !node->is_map()) return node;
    if (!group.empty() && schema_.find(group) >= 0) return node;
    NodeP cur = node;
    const std::string mat_path = group.empty() ? "material" : group + ".material";
    const bool keep_material = schema_.find(mat_path) >= 0;
    std::vector<std::pair<std::string, std::string>> done;  // resolved here: (kind, name)
    for (int round = 0; round < 16; ++round) {
      const Entry* use = cur->find("use");
      const Entry* mat = cur->find("material");
      auto is_done = [&](const char* kind, const Entry* e) {
        if (!e) return true;
        auto name = string_of(*e->value);
        return name &&
               std::find(done.begin(), done.end(), std::make_pair(std::string(kind), *name)) != done.end();
      };
      const bool use_pending = use && !is_done("use", use);
      const bool mat_pending = mat && !is_done("material", mat);
      if (!use_pending && !mat_pending) {
        if (use || (mat && !keep_material)) {
          std::vector<std::string> drop = {"use"};
          if (!keep_material) drop.push_back("material");
          cur = without_keys(cur, drop);
        }
        break;
      }
      NodeP base_use, base_mat;
      if (use_pending) base_use = lookup("use", *use->value, group, stack, done);
      if (mat_pending) base_mat = lookup("material", *mat->value, group, stack, done);
      std::vector<std::string> drop;
      if (use_pending) drop.push_back("use");
      if (mat_pending && !keep_material) drop.push_back("material");
      NodeP next = without_keys(cur, drop);
      if (base_use) next = merge_under(next, base_use);
      if (base_mat) next = merge_under(next, base_mat);
      cur = next;
    }
    // recurse into sub-mappings
    std::shared_ptr<Node> copy;
    for (std::size_t i = 0; i < cur->map.size(); ++i) {
      const Entry& e = cur->map[i];
      if (!e.value->is_map()) continue;
      NodeP r = resolve(e.value, group.empty() ? e.key : group + "." + e.key, stack);
      if (r != e.value) {
        if (!copy) copy = std::make_shared<Node>(*cur);
        copy->map[i].value = r;
      }
    }
    return copy ? NodeP(copy) : cur;
  }

  NodeP lookup(const std::string& kind, const Node& value, const std::string& group,
               std::vector<std::pair<std::string, std::string>>& stack,
               std::vector<std::pair<std::string, std::string>>& done) {
    const std::string where = join(group.empty() ? kind : group + "." + kind);
    auto name = string_of(value);
    if (!name) {
      problems_.add(&value, where,
                    "expected the name of a " + std::string(kind == "use" ? "parameter set" : "material") +
                        ", got " + value.describe());
      return nullptr;
    }
    done.emplace_back(kind, *name);
    const bool is_mat = kind == "material";
    const Node* block =
        ctx_.named ? (is_mat ? ctx_.named->materials.get() : ctx_.named->sets.get()) : nullptr;
    const Json& presets = schema_.spec().presets;
    const char* preset_key = is_mat ? "materials" : "sets";
    NodeP found;
    if (block && block->is_map())
      if (const Entry* e = block->find(*name)) found = e->value;
    // A built-in preset brings only what the stage declares where it is used; a workflow's own `materials:`
    // and `sets:` entries are written by the user, and an undeclared key there is still an error.
    if (!found) found = schema_.preset_at(preset_key, *name, group);
    if (!found) {
      std::vector<std::string> names;
      if (block && block->is_map())
        for (const auto& e : block->map) names.push_back(e.key);
      if (presets.is_object() && presets.contains(preset_key) && presets[preset_key].is_object())
        for (const auto& [k, v] : presets[preset_key].items()) names.push_back(k);
      std::string msg =
          std::string("unknown ") + (is_mat ? "material" : "parameter set") + " '" + *name + "'";
      const std::string h = nearest(*name, names);
      if (!h.empty())
        msg += " (did you mean '" + h + "'?)";
      else if (names.empty())
        msg += is_mat
                   ? " (no `materials:` are defined and stage '" + schema_.spec().name + "' has no presets)"
                   : " (the workflow has no `sets:` block)";
      problems_.add(&value, where, msg);
      return nullptr;
    }
    if (!found->is_map()) {
      problems_.add(found.get(), where,
                    std::string(is_mat ? "material" : "parameter set") + " '" + *name +
                        "' must be a mapping of parameters, got " + found->describe());
      return nullptr;
    }
    const auto key = std::make_pair(kind, *name);
    if (std::find(stack.begin(), stack.end(), key) != stack.end()) {
      problems_.add(&value, where,
                    std::string(is_mat ? "material" : "parameter set") + " '" + *name + "' refers to itself");
      return nullptr;
    }
    return found;
  }

  void walk(const Node& node, const std::string& group, Json& out) {
    for (const Entry& e : node.map) {
      const std::string full = group.empty() ? e.key : group + "." + e.key;
      const int i = schema_.find(full);
      if (i >= 0) {
        Json v = convert_param(schema_.param(i), *e.value, join(full), problems_);
        have_[static_cast<std::size_t>(i)] = 1;
        if (!v.is_null()) set_json(out, full, std::move(v));
      } else if (schema_.is_group(full)) {
        if (e.value->is_map()) {
          walk(*e.value, full, out);
        } else {
          std::string kids;
          for (const auto& k : schema_.children(full)) kids += (kids.empty() ? "" : ", ") + k;
          problems_.add(e.value.get(), join(full),
                        "'" + full + "' is a group of parameters (" + kids + "), expected a mapping, got " +
                            e.value->describe());
        }
      } else if (schema_.spec().open_params) {
        set_json(out, full, to_json(*e.value));
      } else {
        Diagnostic d;
        if (e.value->file)
          d.file = *e.value->file;
        else if (ctx_.file)
          d.file = *ctx_.file;
        d.line = e.line;
        d.column = e.column;
        d.path = e.value->where.empty() ? join(full) : e.value->where;
        d.message =
            "unknown parameter '" + full + "' of stage '" + schema_.spec().name + "'" + schema_.hint(full);
        problems_.add(std::move(d));
      }
    }
  }
};

}  // namespace

Json canonicalize(const Schema& schema, const NodeP& params, const CanonContext& ctx, Problems& problems) {
  return Canonicalizer(schema, ctx, problems).run(params);
}

}  // namespace dpiflow::wf
