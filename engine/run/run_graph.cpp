#include "engine/run/run_graph.hpp"

namespace dpiflow::run {
namespace {

std::vector<std::uint32_t> post_order_rank(const std::vector<std::vector<std::uint32_t>>& up,
                                           const std::vector<std::uint32_t>& down_off) {
  const std::size_t n = up.size();
  constexpr std::uint32_t kUnseen = UINT32_MAX, kOnStack = UINT32_MAX - 1;
  std::vector<std::uint32_t> rank(n, kUnseen);
  std::uint32_t next = 0;
  std::vector<std::pair<std::uint32_t, std::size_t>> stack;  // (task, next upstream to visit)
  for (std::size_t s0 = 0; s0 < n; ++s0) {
    if (down_off[s0 + 1] != down_off[s0] || rank[s0] != kUnseen) continue;  // not a sink, or seen
    rank[s0] = kOnStack;
    stack.emplace_back(std::uint32_t(s0), 0);
    while (!stack.empty()) {
      auto& [t, k] = stack.back();
      if (k < up[t].size()) {
        const auto u = up[t][k++];
        if (u != RunGraph::kOutside && rank[u] == kUnseen) {
          rank[u] = kOnStack;
          stack.emplace_back(u, 0);
        }
      } else {
        rank[t] = next++;
        stack.pop_back();
      }
    }
  }
  return rank;
}

}  // namespace

RunGraph::RunGraph(const Workflow& wf, const std::set<std::string>& rerun) {
  const std::size_t n = wf.tasks.size();
  up.resize(n);
  forced.assign(n, 0);
  down_off.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& t = wf.tasks[i];
    bool f = rerun.count(t.stage) || rerun.count(t.name);
    for (const auto& u : t.upstream) {
      auto it = wf.index.find(u);
      const std::uint32_t j = it == wf.index.end() ? kOutside : std::uint32_t(it->second);
      up[i].push_back(j);
      if (j != kOutside) {
        ++down_off[j + 1];
        if (forced[j]) f = true;
      }
    }
    forced[i] = f;
  }
  for (std::size_t i = 0; i < n; ++i) down_off[i + 1] += down_off[i];
  down.resize(down_off[n]);
  std::vector<std::uint32_t> fill(down_off.begin(), down_off.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    for (auto j : up[i])
      if (j != kOutside) down[fill[j]++] = std::uint32_t(i);
  rank = post_order_rank(up, down_off);
}

}  // namespace dpiflow::run
