// GCC 12 reports a false -Wdangling-pointer inside yaml-cpp 0.7's node iterators (impl.h), instantiated here.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic ignored "-Wdangling-pointer"
#endif
#include "engine/workflow/tree.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace dpiflow::wf {

const Entry* Node::find(std::string_view key) const {
  for (const auto& e : map)
    if (e.key == key) return &e;
  return nullptr;
}

std::string Node::describe() const {
  switch (kind) {
    case Kind::Null:
      return "nothing (null)";
    case Kind::Scalar:
      return "'" + text + "'";
    case Kind::Value:
      return value.is_string() ? "'" + value.get<std::string>() + "'" : value.dump();
    case Kind::Seq:
      return "a list";
    case Kind::Map:
      return "a mapping";
  }
  return "?";
}

void Problems::add(Diagnostic d) {
  ++total_;
  std::string f = d.format();
  if (!seen_.insert(f).second) return;
  if (list_.size() >= cap_) {
    ++dropped_;
    return;
  }
  list_.push_back(std::move(d));
}

void Problems::add(const Node* at, const std::string& fallback_path, const std::string& message,
                   bool keep_path) {
  Diagnostic d;
  if (at) {
    if (at->file) d.file = *at->file;
    d.line = at->line;
    d.column = at->column;
    d.path = at->where.empty() || keep_path ? fallback_path : at->where;
  } else {
    d.path = fallback_path;
  }
  d.message = message;
  add(std::move(d));
}

std::vector<Diagnostic> Problems::take() {
  auto out = std::move(list_);
  if (dropped_) {
    Diagnostic d;
    d.message = "... and " + std::to_string(dropped_) + " more problems";
    out.push_back(d);
  }
  list_.clear();
  dropped_ = 0;
  seen_.clear();
  return out;
}

namespace {

void set_mark(Node& n, const YAML::Mark& m) {
  n.line = m.line >= 0 ? m.line + 1 : 0;
  n.column = m.column >= 0 ? m.column + 1 : 0;
}

std::string child_path(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

// Insert (key, value) into map `n`, splitting dotted keys when asked. Reports duplicates.
void insert_entry(Node& n, std::vector<std::string> segs, std::size_t i, NodeP value, int line, int column,
                  const FileP& file, const std::string& where, bool merge_maps, Problems& problems) {
  const std::string key = segs[i];  // a copy: segs moves on below
  Entry* existing = nullptr;
  for (auto& e : n.map)
    if (e.key == key) existing = &e;
  if (i + 1 == segs.size()) {
    if (existing) {
      if (merge_maps && existing->value->is_map() && value->is_map()) {
        existing->value = merge_under(existing->value, value);
        return;
      }
      Diagnostic d;
      if (file) d.file = *file;
      d.line = line;
      d.column = column;
      d.path = child_path(where, key);
      d.message = "duplicate key '" + key + "' (first given at line " + std::to_string(existing->line) + ")";
      problems.add(std::move(d));
      return;
    }
    n.map.push_back({key, std::move(value), line, column});
    return;
  }
  // intermediate segment of a dotted key
  auto child = std::make_shared<Node>();
  if (existing) {
    if (!existing->value->is_map()) {
      Diagnostic d;
      if (file) d.file = *file;
      d.line = line;
      d.column = column;
      d.path = child_path(where, key);
      d.message = "'" + key + "' is given both as a value and as a mapping";
      problems.add(std::move(d));
      return;
    }
    *child = *existing->value;
  } else {
    child->kind = Node::Kind::Map;
    child->file = file;
    child->line = line;
    child->column = column;
    child->where = child_path(where, key);
  }
  insert_entry(*child, std::move(segs), i + 1, std::move(value), line, column, file, child_path(where, key),
               merge_maps, problems);
  if (existing)
    existing->value = child;
  else
    n.map.push_back({key, child, line, column});
}

}  // namespace

NodeP from_yaml(const YAML::Node& y, const FileP& file, const std::string& where, const BuildOptions& opt,
                Problems& problems) {
  auto n = std::make_shared<Node>();
  n->file = file;
  n->where = where;
  set_mark(*n, y.Mark());
  switch (y.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      n->kind = Node::Kind::Null;
      break;
    case YAML::NodeType::Scalar:
      n->kind = Node::Kind::Scalar;
      n->text = y.Scalar();
      n->quoted = y.Tag() == "!";
      break;
    case YAML::NodeType::Sequence: {
      n->kind = Node::Kind::Seq;
      std::size_t i = 0;
      for (const auto& item : y) {
        n->seq.push_back(from_yaml(item, file, where + "[" + std::to_string(i) + "]", opt, problems));
        ++i;
      }
      break;
    }
    case YAML::NodeType::Map: {
      n->kind = Node::Kind::Map;
      const bool split = opt.split_dots || (opt.split_at && opt.split_at(where));
      std::vector<NodeP> merges;  // YAML merge keys "<<", applied underneath
      for (auto it = y.begin(); it != y.end(); ++it) {
        const YAML::Node k = it->first;  // a copy: it-> yields a temporary proxy
        Node keymark;
        set_mark(keymark, k.Mark());
        if (!k.IsScalar()) {
          Diagnostic d;
          if (file) d.file = *file;
          d.line = keymark.line;
          d.column = keymark.column;
          d.path = where;
          d.message = "a mapping key must be a plain name, not a list or a mapping";
          problems.add(std::move(d));
          continue;
        }
        const std::string key = k.Scalar();
        if (key == "<<") {
          auto v = from_yaml(it->second, file, where, opt, problems);
          if (v->is_map())
            merges.push_back(v);
          else if (v->is_seq())
            for (const auto& m : v->seq) merges.push_back(m);
          continue;
        }
        std::vector<std::string> segs;
        if (split && key.find('.') != std::string::npos)
          segs = split_path(key);
        else
          segs = {key};
        bool empty_seg = false;
        for (const auto& s : segs) empty_seg |= s.empty();
        if (empty_seg) {
          Diagnostic d;
          if (file) d.file = *file;
          d.line = keymark.line;
          d.column = keymark.column;
          d.path = child_path(where, key);
          d.message = "malformed key path '" + key + "'";
          problems.add(std::move(d));
          continue;
        }
        std::string vwhere = where;
        for (const auto& s : segs) vwhere = child_path(vwhere, s);
        auto v = from_yaml(it->second, file, vwhere, opt, problems);
        if (v->kind == Node::Kind::Null && v->line == 0) {  // "key:" with nothing: locate at the key
          auto copy = std::make_shared<Node>(*v);
          copy->line = keymark.line;
          copy->column = keymark.column;
          v = copy;
        }
        insert_entry(*n, std::move(segs), 0, std::move(v), keymark.line, keymark.column, file, where, split,
                     problems);
      }
      NodeP out = n;
      for (const auto& m : merges)
        if (m->is_map()) out = merge_under(out, m);
      return out;
    }
  }
  return n;
}

NodeP from_json(const Json& j, const FileP& file, int line, int column, const std::string& where) {
  auto n = std::make_shared<Node>();
  n->file = file;
  n->line = line;
  n->column = column;
  n->where = where;
  if (j.is_object()) {
    n->kind = Node::Kind::Map;
    for (const auto& [k, v] : j.items())
      n->map.push_back(
          {k, from_json(v, file, line, column, where.empty() ? "" : where + "." + k), line, column});
  } else if (j.is_array()) {
    n->kind = Node::Kind::Seq;
    std::size_t i = 0;
    for (const auto& v : j) {
      n->seq.push_back(
          from_json(v, file, line, column, where.empty() ? "" : where + "[" + std::to_string(i) + "]"));
      ++i;
    }
  } else if (j.is_null()) {
    n->kind = Node::Kind::Null;
  } else {
    n->kind = Node::Kind::Value;
    n->value = j;
  }
  return n;
}

NodeP make_value(Json v, const FileP& file, int line, int column, std::string where) {
  auto n = std::make_shared<Node>();
  n->kind = Node::Kind::Value;
  n->value = std::move(v);
  n->file = file;
  n->line = line;
  n->column = column;
  n->where = std::move(where);
  return n;
}

std::vector<std::string> split_path(std::string_view dotted) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = dotted.find('.', start);
    out.emplace_back(
        dotted.substr(start, dot == std::string_view::npos ? std::string_view::npos : dot - start));
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  return out;
}

const Node* get_path(const Node* root, const std::vector<std::string>& path) {
  const Node* cur = root;
  for (const auto& seg : path) {
    if (!cur || !cur->is_map()) return nullptr;
    const Entry* e = cur->find(seg);
    cur = e ? e->value.get() : nullptr;
  }
  return cur;
}

const Node* locate_path(const Node* root, const std::string& dotted, bool* exact) {
  *exact = false;
  const Node* cur = root;
  const Node* best = nullptr;
  for (const auto& seg : split_path(dotted)) {
    if (!cur) return best;
    std::size_t br = seg.find('[');
    const std::string key = seg.substr(0, br);
    if (!key.empty()) {
      const Entry* e = cur && cur->is_map() ? cur->find(key) : nullptr;
      if (!e) return best;
      cur = e->value.get();
      if (cur->line) best = cur;
    }
    while (br != std::string::npos) {
      const std::size_t close = seg.find(']', br);
      if (close == std::string::npos) return best;
      const std::size_t i = std::strtoul(seg.c_str() + br + 1, nullptr, 10);
      if (!cur->is_seq() || i >= cur->seq.size()) return best;
      cur = cur->seq[i].get();
      if (cur->line) best = cur;
      br = seg.find('[', close);
    }
  }
  *exact = cur != nullptr && cur == best;
  return best;
}

namespace {
NodeP set_path_at(const NodeP& root, const std::vector<std::string>& path, std::size_t i, const NodeP& value,
                  std::string* error) {
  auto n = std::make_shared<Node>();
  if (root) {
    if (!root->is_map()) {
      if (error) *error = "'" + path[i - 1] + "' is not a mapping, cannot set '" + path[i] + "' inside it";
      return nullptr;
    }
    *n = *root;
  } else {
    n->kind = Node::Kind::Map;
    n->file = value->file;
    n->line = value->line;
    n->column = value->column;
  }
  Entry* e = nullptr;
  for (auto& x : n->map)
    if (x.key == path[i]) e = &x;
  NodeP child;
  if (i + 1 == path.size()) {
    child = value;
  } else {
    child = set_path_at(e ? e->value : nullptr, path, i + 1, value, error);
    if (!child) return nullptr;
  }
  if (e)
    e->value = child;
  else
    n->map.push_back({path[i], child, value->line, value->column});
  return n;
}
}  // namespace

NodeP set_path(const NodeP& root, const std::vector<std::string>& path, const NodeP& value,
               std::string* error) {
  if (path.empty()) return value;
  return set_path_at(root, path, 0, value, error);
}

NodeP merge_under(const NodeP& top, const NodeP& base) {
  if (!base || !base->is_map()) return top;
  if (!top || !top->is_map()) return top ? top : base;
  auto n = std::make_shared<Node>(*top);
  for (auto& e : n->map) {
    const Entry* b = base->find(e.key);
    if (b && e.value->is_map() && b->value->is_map()) e.value = merge_under(e.value, b->value);
  }
  for (const auto& b : base->map)
    if (!top->find(b.key)) n->map.push_back(b);
  return n;
}

NodeP without_keys(const NodeP& m, const std::vector<std::string>& drop) {
  auto n = std::make_shared<Node>(*m);
  std::erase_if(n->map, [&](const Entry& e) {
    for (const auto& d : drop)
      if (e.key == d) return true;
    return false;
  });
  return n;
}

Json scalar_json(const std::string& t, bool quoted) {
  if (quoted) return t;
  if (t.empty() || t == "~" || t == "null" || t == "Null" || t == "NULL") return nullptr;
  if (t == "true" || t == "True" || t == "TRUE") return true;
  if (t == "false" || t == "False" || t == "FALSE") return false;
  const char* b = t.data();
  const char* e = t.data() + t.size();
  if (*b == '+') ++b;
  {
    std::int64_t i = 0;
    auto [p, ec] = std::from_chars(b, e, i);
    if (ec == std::errc() && p == e) return i;
  }
  {
    double d = 0;
    auto [p, ec] = std::from_chars(b, e, d);
    if (ec == std::errc() && p == e && std::isfinite(d)) return d;
  }
  return t;
}

Json to_json(const Node& n) {
  switch (n.kind) {
    case Node::Kind::Null:
      return nullptr;
    case Node::Kind::Scalar:
      return scalar_json(n.text, n.quoted);
    case Node::Kind::Value:
      return n.value;
    case Node::Kind::Seq: {
      Json a = Json::array();
      for (const auto& c : n.seq) a.push_back(to_json(*c));
      return a;
    }
    case Node::Kind::Map: {
      Json o = Json::object();
      for (const auto& e : n.map) o[e.key] = to_json(*e.value);
      return o;
    }
  }
  return nullptr;
}

}  // namespace dpiflow::wf
