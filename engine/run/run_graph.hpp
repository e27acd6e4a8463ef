// A workflow's tasks as the scheduler walks them: upstream positions, downstream edges in one flat array,
// which tasks --rerun forces, and the order ready tasks leave in.
#pragma once
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "engine/workflow.hpp"

namespace dpiflow::run {

struct RunGraph {
  static constexpr std::uint32_t kOutside = UINT32_MAX;  // an upstream key that is not in the workflow

  std::vector<std::vector<std::uint32_t>> up;  // per task, its upstream tasks' positions (kOutside if none)
  std::vector<std::uint32_t> down_off, down;   // task i's dependents: down[down_off[i] .. down_off[i + 1])
  std::vector<char> forced;                    // named by --rerun, or downstream of such a task
  // Ready tasks leave in the order of a depth-first post-order from the sinks (tasks nothing in the workflow
  // depends on, in workflow order): each result's whole upstream, then that result, before the next one's. A
  // campaign thus delivers its first end results early instead of running every task of a stage before any
  // of the next (the order of a first-in first-out queue).
  std::vector<std::uint32_t> rank;

  // `wf.tasks` is in topological order (upstream first).
  RunGraph(const Workflow& wf, const std::set<std::string>& rerun);
};

}  // namespace dpiflow::run
