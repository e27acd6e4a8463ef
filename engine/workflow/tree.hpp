// An immutable document tree that remembers where each value came from (file, line, column, key path).
// Built from yaml-cpp nodes (with their Marks) or from JSON (defaults, presets, derived parameters). Sweeps
// and presets produce new trees by path copying, so one parsed file is shared by every task expanded from it.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "engine/core/diagnostic.hpp"
#include "engine/core/json.hpp"

namespace dpiflow::wf {

struct Node;
using NodeP = std::shared_ptr<const Node>;
using FileP = std::shared_ptr<const std::string>;

struct Entry {
  std::string key;
  NodeP value;
  int line = 0, column = 0;  // of the key
};

struct Node {
  enum class Kind { Null, Scalar, Value, Seq, Map };
  Kind kind = Kind::Null;
  std::string text;     // Scalar: the YAML text
  bool quoted = false;  // Scalar: written in quotes (always a string)
  Json value;           // Value: a JSON scalar (from defaults, presets, generated sweep points)
  std::vector<Entry> map;
  std::vector<NodeP> seq;
  FileP file;  // null when synthetic
  int line = 0, column = 0;
  std::string where;  // key path in its file ("tasks.impact.sweep.velocity[2]"); "" when synthetic

  bool is_map() const { return kind == Kind::Map; }
  bool is_seq() const { return kind == Kind::Seq; }
  bool is_scalar() const { return kind == Kind::Scalar || kind == Kind::Value; }
  const Entry* find(std::string_view key) const;
  // "a mapping", "a list", "'text'": for messages.
  std::string describe() const;
};

// Diagnostics sink: keeps every distinct problem once, in the order found, up to a cap.
class Problems {
 public:
  explicit Problems(std::size_t cap = 500) : cap_(cap) {}
  void add(Diagnostic d);
  // Located at `at` (file, line, column); the path is at->where unless it is empty or keep_path is set.
  void add(const Node* at, const std::string& fallback_path, const std::string& message,
           bool keep_path = false);
  bool empty() const { return list_.empty(); }
  std::size_t size() const { return list_.size(); }
  // Every add() counts here, also repeats that are not listed again: compare before/after to know whether a
  // step found problems.
  std::size_t total() const { return total_; }
  bool full() const { return list_.size() >= cap_; }
  std::vector<Diagnostic> take();

 private:
  std::size_t cap_;
  std::size_t dropped_ = 0;
  std::size_t total_ = 0;
  std::vector<Diagnostic> list_;
  std::unordered_set<std::string> seen_;  // formatted, for de-duplication
};

struct BuildOptions {
  bool split_dots = false;  // "carrier.diameter: x" becomes carrier: {diameter: x}
  // Or decide per mapping, from its key path (e.g. only under `tasks.*.params`).
  std::function<bool(const std::string& where)> split_at;
};

// From yaml-cpp. `where` is the key path of `node` itself. Duplicate keys and non-scalar keys are reported.
NodeP from_yaml(const YAML::Node& node, const FileP& file, const std::string& where, const BuildOptions& opt,
                Problems& problems);
// From JSON; every node gets the given location (that of whatever brought the JSON in).
NodeP from_json(const Json& j, const FileP& file, int line, int column, const std::string& where);
// A generated scalar.
NodeP make_value(Json v, const FileP& file, int line, int column, std::string where);

// Split "a.b.c" into segments.
std::vector<std::string> split_path(std::string_view dotted);
// The node at a dotted path (through maps only); null if absent.
const Node* get_path(const Node* root, const std::vector<std::string>& path);
// The node at a key path with list indices ("particles[2].velocity[0]"), or the deepest one on the way that
// has a location (null if none); *exact tells whether it is the one the whole path names.
const Node* locate_path(const Node* root, const std::string& dotted, bool* exact);
// A copy of `root` (a map, or null = empty map) with `value` set at `path`, creating maps on the way (they
// take the location of `value`). Returns null and sets *error if an intermediate value is not a mapping.
NodeP set_path(const NodeP& root, const std::vector<std::string>& path, const NodeP& value,
               std::string* error);
// `top`'s entries win; where both hold a mapping under the same key, they merge recursively.
NodeP merge_under(const NodeP& top, const NodeP& base);
// `m` without the entries whose key is in `drop`.
NodeP without_keys(const NodeP& m, const std::vector<std::string>& drop);

// Generic JSON of a node (YAML 1.2 core schema for plain scalars: null, true/false, integers, floats, else
// text).
Json to_json(const Node& n);
// A plain scalar's JSON (as to_json).
Json scalar_json(const std::string& text, bool quoted);

}  // namespace dpiflow::wf
