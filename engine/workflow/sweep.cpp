#include "engine/workflow/sweep.hpp"

#include <algorithm>
#include <charconv>

#include "engine/core/registry.hpp"
#include "engine/core/units.hpp"
#include "engine/workflow/lhs.hpp"

namespace dpiflow::wf {
namespace {

const std::vector<std::string> kBlocks = {"grid", "zip", "list", "latin_hypercube"};

Sweep one_empty_point() {
  Sweep s;
  s.points.emplace_back();
  return s;
}

class SweepParser {
 public:
  SweepParser(const Schema& s, Problems& p) : schema_(s), problems_(p) {}

  Sweep block(const Node& n) {
    if (n.is_seq()) {
      Sweep acc = one_empty_point();
      for (const auto& b : n.seq) acc = product(std::move(acc), block(*b), *b);
      return acc;
    }
    if (!n.is_map()) {
      problems_.add(&n, n.where,
                    "a sweep is a mapping (path: [values]), a block (grid, zip, list, latin_hypercube) "
                    "or a list of blocks, got " +
                        n.describe());
      return one_empty_point();
    }
    bool any_block = false, any_path = false;
    for (const auto& e : n.map)
      (std::find(kBlocks.begin(), kBlocks.end(), e.key) != kBlocks.end() ? any_block : any_path) = true;
    if (!any_block) return grid(n);
    Sweep acc = one_empty_point();
    for (const auto& e : n.map) {
      const Node& v = *e.value;
      if (e.key == "grid")
        acc = product(std::move(acc), grid(v), v);
      else if (e.key == "zip")
        acc = product(std::move(acc), zip(v), v);
      else if (e.key == "list")
        acc = product(std::move(acc), list(v), v);
      else if (e.key == "latin_hypercube")
        acc = product(std::move(acc), lhs(v), v);
      else
        problems_.add(e.value.get(), e.value->where,
                      "'" + e.key +
                          "' next to a sweep block: put plain paths inside a `grid:` block "
                          "(or write the blocks as a list)");
    }
    (void)any_path;
    return acc;
  }

 private:
  const Schema& schema_;
  Problems& problems_;

  // Index of `path` in s.dims (added if new); -1 if the path cannot be swept (reported).
  int dim(Sweep& s, const std::string& path, const Entry& e) {
    for (std::size_t i = 0; i < s.dims.size(); ++i)
      if (s.dims[i].path == path) return static_cast<int>(i);
    auto segs = split_path(path);
    bool bad = path.empty();
    for (const auto& seg : segs) bad |= seg.empty();
    if (bad) {
      key_problem(e, "malformed parameter path '" + path + "'");
      return -1;
    }
    if (!schema_.settable(path)) {
      key_problem(
          e, "unknown parameter '" + path + "' of stage '" + schema_.spec().name + "'" + schema_.hint(path));
      return -1;
    }
    s.dims.push_back({path, std::move(segs)});
    return static_cast<int>(s.dims.size() - 1);
  }

  void key_problem(const Entry& e, const std::string& msg) {
    Diagnostic d;
    if (e.value->file) d.file = *e.value->file;
    d.line = e.line;
    d.column = e.column;
    d.path = e.value->where;
    d.message = msg;
    problems_.add(std::move(d));
  }

  bool levels_ok(const Entry& e) {
    if (!e.value->is_seq()) {
      problems_.add(e.value.get(), e.value->where,
                    "swept values must be a list, e.g. [" +
                        (e.value->is_scalar() ? e.value->describe() : "...") +
                        ", ...]; to fix a single value, put it under `params`");
      return false;
    }
    if (e.value->seq.empty()) {
      problems_.add(e.value.get(), e.value->where, "empty list of swept values");
      return false;
    }
    return true;
  }

  Sweep grid(const Node& n) {
    if (!n.is_map()) {
      problems_.add(&n, n.where, "grid: expected a mapping of path: [values], got " + n.describe());
      return one_empty_point();
    }
    Sweep acc = one_empty_point();
    for (const auto& e : n.map) {
      if (!levels_ok(e)) continue;
      Sweep one;
      const int d = dim(one, e.key, e);
      if (d < 0) continue;
      for (const auto& v : e.value->seq) one.points.push_back({{d, v}});
      acc = product(std::move(acc), std::move(one), *e.value);
    }
    return acc;
  }

  Sweep zip(const Node& n) {
    if (!n.is_map()) {
      problems_.add(&n, n.where, "zip: expected a mapping of path: [values], got " + n.describe());
      return one_empty_point();
    }
    Sweep s;
    std::size_t len = 0;
    const Entry* first = nullptr;
    bool ok = true;
    for (const auto& e : n.map) {
      if (!levels_ok(e)) {
        ok = false;
        continue;
      }
      if (!first) {
        first = &e;
        len = e.value->seq.size();
      } else if (e.value->seq.size() != len) {
        problems_.add(e.value.get(), e.value->where,
                      "zip: '" + e.key + "' has " + std::to_string(e.value->seq.size()) + " values but '" +
                          first->key + "' has " + std::to_string(len) + " (zip pairs lists of equal length)");
        ok = false;
      }
    }
    if (!ok || !first) return one_empty_point();
    s.points.resize(len);
    for (const auto& e : n.map) {
      const int d = dim(s, e.key, e);
      if (d < 0) continue;
      for (std::size_t i = 0; i < len; ++i) s.points[i].emplace_back(d, e.value->seq[i]);
    }
    return s;
  }

  Sweep list(const Node& n) {
    if (!n.is_seq() || n.seq.empty()) {
      problems_.add(&n, n.where,
                    "list: expected a non-empty list of points {path: value, ...}, got " + n.describe());
      return one_empty_point();
    }
    Sweep s;
    for (const auto& pt : n.seq) {
      if (!pt->is_map()) {
        problems_.add(pt.get(), pt->where,
                      "list: each point is a mapping {path: value, ...}, got " + pt->describe());
        continue;
      }
      std::vector<std::pair<int, NodeP>> point;
      for (const auto& e : pt->map) {
        const int d = dim(s, e.key, e);
        if (d >= 0) point.emplace_back(d, e.value);
      }
      s.points.push_back(std::move(point));
    }
    if (s.points.empty()) return one_empty_point();
    return s;
  }

  std::optional<std::uint64_t> integer(const Node& n, const std::string& what) {
    std::uint64_t v = 0;
    if (n.kind == Node::Kind::Scalar) {
      auto [p, ec] = std::from_chars(n.text.data(), n.text.data() + n.text.size(), v);
      if (ec == std::errc() && p == n.text.data() + n.text.size()) return v;
    }
    problems_.add(&n, n.where, what + ": expected a non-negative integer, got " + n.describe());
    return std::nullopt;
  }

  Sweep lhs(const Node& n) {
    if (!n.is_map()) {
      problems_.add(
          &n, n.where,
          "latin_hypercube: expected {samples: N, seed: S, ranges: {path: [lo, hi]}}, got " + n.describe());
      return one_empty_point();
    }
    std::optional<std::uint64_t> samples, seed;
    const Entry* ranges = nullptr;
    for (const auto& e : n.map) {
      if (e.key == "samples")
        samples = integer(*e.value, "samples");
      else if (e.key == "seed")
        seed = integer(*e.value, "seed");
      else if (e.key == "ranges")
        ranges = &e;
      else {
        std::string h = nearest(e.key, {"samples", "seed", "ranges"});
        key_problem(e, "unknown key '" + e.key + "' in latin_hypercube" +
                           (h.empty() ? "" : " (did you mean '" + h + "'?)"));
      }
    }
    bool ok = true;
    for (const char* k : {"samples", "seed", "ranges"})
      if (!n.find(k)) {
        problems_.add(&n, n.where, std::string("latin_hypercube: missing '") + k + "'");
        ok = false;
      }
    if (samples && *samples == 0) {
      problems_.add(n.find("samples")->value.get(), n.find("samples")->value->where,
                    "samples must be at least 1");
      ok = false;
    }
    if (samples && *samples > kMaxPoints) {
      problems_.add(n.find("samples")->value.get(), n.find("samples")->value->where, "too many samples");
      ok = false;
    }
    if (!ok || !samples || !seed || !ranges) return one_empty_point();
    if (!ranges->value->is_map() || ranges->value->map.empty()) {
      problems_.add(ranges->value.get(), ranges->value->where,
                    "ranges: expected a mapping of path: [lo, hi]");
      return one_empty_point();
    }
    // dimensions in sorted path order, so that reordering the YAML keys changes nothing
    std::vector<const Entry*> entries;
    for (const auto& e : ranges->value->map) entries.push_back(&e);
    std::sort(entries.begin(), entries.end(), [](const Entry* a, const Entry* b) { return a->key < b->key; });
    Sweep s;
    struct R {
      int dim;
      double lo, hi;
      const Entry* e;
    };
    std::vector<R> rs;
    for (const Entry* e : entries) {
      const Node& v = *e->value;
      if (!v.is_seq() || v.seq.size() != 2) {
        problems_.add(&v, v.where, "a range is [lo, hi], got " + v.describe());
        ok = false;
        continue;
      }
      const int pi = schema_.find(e->key);
      std::string unit;
      if (pi >= 0) {
        if (schema_.param(pi).type != ParamType::Number) {
          key_problem(*e, "latin_hypercube ranges need number parameters; '" + e->key + "' is not one");
          ok = false;
          continue;
        }
        unit = schema_.param(pi).unit;
      }
      double b[2] = {0, 0};
      bool vals = true;
      for (int k = 0; k < 2; ++k) {
        std::string err;
        auto q = quantity_of(*v.seq[k], unit, &err);
        if (!q) {
          problems_.add(v.seq[k].get(), v.seq[k]->where,
                        err.empty() ? "expected a number, got " + v.seq[k]->describe() : err);
          vals = false;
        } else {
          b[k] = canonical_double(*q);  // "50 um" and "0.05 mm" give the same points
        }
      }
      if (!vals) {
        ok = false;
        continue;
      }
      if (!(b[0] < b[1])) {
        problems_.add(&v, v.where, "a range needs lo < hi");
        ok = false;
        continue;
      }
      const int d = dim(s, e->key, *e);
      if (d < 0) {
        ok = false;
        continue;
      }
      rs.push_back({d, b[0], b[1], e});
    }
    if (!ok) return one_empty_point();
    const auto u = latin_hypercube(*samples, rs.size(), *seed);
    s.points.resize(*samples);
    for (std::size_t i = 0; i < *samples; ++i)
      for (std::size_t d = 0; d < rs.size(); ++d) {
        const R& r = rs[d];
        const double x = r.lo + u[i][d] * (r.hi - r.lo);
        s.points[i].emplace_back(r.dim,
                                 make_value(x, r.e->value->file, r.e->line, r.e->column, r.e->value->where));
      }
    return s;
  }

  Sweep product(Sweep a, Sweep b, const Node& at) {
    if (b.points.size() == 1 && b.points[0].empty()) return a;
    if (a.points.size() == 1 && a.points[0].empty()) return b;
    std::vector<int> remap(b.dims.size());
    for (std::size_t j = 0; j < b.dims.size(); ++j) {
      bool dup = false;
      for (const auto& d : a.dims) dup |= d.path == b.dims[j].path;
      if (dup) {
        problems_.add(&at, at.where, "'" + b.dims[j].path + "' is swept twice");
        return a;
      }
      remap[j] = static_cast<int>(a.dims.size());
      a.dims.push_back(b.dims[j]);
    }
    if (a.points.size() * b.points.size() > kMaxPoints) {
      problems_.add(&at, at.where,
                    "the sweep has " + std::to_string(a.points.size() * b.points.size()) +
                        " points, more than the limit of " + std::to_string(kMaxPoints));
      return a;
    }
    Sweep out;
    out.dims = std::move(a.dims);
    out.points.reserve(a.points.size() * b.points.size());
    for (const auto& pa : a.points)
      for (const auto& pb : b.points) {
        auto p = pa;
        for (const auto& [d, v] : pb) p.emplace_back(remap[static_cast<std::size_t>(d)], v);
        out.points.push_back(std::move(p));
      }
    return out;
  }
};

}  // namespace

Sweep parse_sweep(const NodeP& node, const Schema& schema, Problems& problems) {
  if (!node || node->kind == Node::Kind::Null) return one_empty_point();
  return SweepParser(schema, problems).block(*node);
}

}  // namespace dpiflow::wf
