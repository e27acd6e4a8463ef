// Sweeps: the design points of one workflow task. A mapping path -> list is a grid (cartesian product);
// explicit blocks {grid: ...}, {zip: ...}, {list: [...]}, {latin_hypercube: {samples, seed, ranges}}; a list
// of blocks is their cartesian product. A point is a set of (path, value) pairs: identified by values, never
// by indices.
#pragma once
#include <string>
#include <vector>

#include "engine/workflow/schema.hpp"
#include "engine/workflow/tree.hpp"

namespace dpiflow::wf {

struct SweepDim {
  std::string path;               // dotted parameter path ("carrier.diameter")
  std::vector<std::string> segs;  // split
};

struct Sweep {
  std::vector<SweepDim> dims;
  // Each point: (index into dims, value node). A point may leave some dims out (explicit lists).
  std::vector<std::vector<std::pair<int, NodeP>>> points;
};

// Parses `node` (null = no sweep: one empty point). Problems are reported with the key paths of the file.
Sweep parse_sweep(const NodeP& node, const Schema& schema, Problems& problems);

// Upper bound on the points of one task's sweep (a guard against typos such as a 10^9-point grid).
constexpr std::size_t kMaxPoints = 10'000'000;

}  // namespace dpiflow::wf
