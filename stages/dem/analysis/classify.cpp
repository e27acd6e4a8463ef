#include "stages/dem/analysis/classify.hpp"

#include <unordered_map>

#include "stages/dem/analysis/union_find.hpp"

namespace dpiflow::dem {

Classification Classifier::classify(const System& s) {
  const std::size_t np = s.particles.size();
  // node of each particle: drugs 0..n-1, carrier n, others none
  std::vector<int> node(np, -1);
  for (std::size_t k = 0; k < drugs_.size(); ++k)
    node[static_cast<std::size_t>(drugs_[k])] = static_cast<int>(k);
  const int carrier_node = static_cast<int>(drugs_.size());
  node[static_cast<std::size_t>(carrier_)] = carrier_node;
  UnionFind uf(drugs_.size() + 1);
  std::vector<std::uint8_t> on_wall(drugs_.size(), 0);
  std::unordered_set<std::uint64_t> now;
  const auto npl = static_cast<std::uint64_t>(np) + 1;
  auto key = [&](int i, int j) {
    const auto a = static_cast<std::uint64_t>(i);
    const auto b = j >= 0 ? static_cast<std::uint64_t>(j) : npl + static_cast<std::uint64_t>(-1 - j);
    return a * (npl + 64) + b;
  };
  s.for_each_near(h_unlink_, [&](int i, int j, double gap) {
    const std::uint64_t k = key(i, j);
    if (gap > h_link_ && !linked_.count(k)) return;
    now.insert(k);
    const int ni = node[static_cast<std::size_t>(i)];
    if (ni < 0) return;
    if (j < 0) {
      if (ni != carrier_node) on_wall[static_cast<std::size_t>(ni)] = 1;
      return;
    }
    const int nj = node[static_cast<std::size_t>(j)];
    if (nj < 0) return;
    // a particle embedded in the wall by the pinch rule is part of the wall: its neighbours touch the wall
    const bool ei = s.embedded(static_cast<std::size_t>(i)), ej = s.embedded(static_cast<std::size_t>(j));
    if (ei || ej) {
      if (ei && nj != carrier_node) on_wall[static_cast<std::size_t>(nj)] = 1;
      if (ej && ni != carrier_node) on_wall[static_cast<std::size_t>(ni)] = 1;
      return;
    }
    uf.unite(static_cast<std::size_t>(ni), static_cast<std::size_t>(nj));
  });
  linked_.swap(now);
  Classification c;
  c.cls.assign(drugs_.size(), DrugClass::Airborne);
  const std::size_t croot = uf.find(static_cast<std::size_t>(carrier_node));
  std::unordered_map<std::size_t, std::uint8_t> root_on_wall;
  for (std::size_t k = 0; k < drugs_.size(); ++k)
    if (on_wall[k]) root_on_wall[uf.find(k)] = 1;
  std::unordered_map<std::size_t, std::size_t> frag_of_root;
  for (std::size_t k = 0; k < drugs_.size(); ++k) {
    const std::size_t r = uf.find(k);
    if (s.embedded(static_cast<std::size_t>(drugs_[k]))) {
      c.cls[k] = DrugClass::Deposited;
      ++c.n_deposited;
    } else if (r == croot) {
      c.cls[k] = DrugClass::Residue;
      ++c.n_residue;
    } else if (root_on_wall.count(r)) {
      c.cls[k] = DrugClass::Deposited;
      ++c.n_deposited;
    } else {
      ++c.n_airborne;
      auto [it, fresh] = frag_of_root.emplace(r, c.fragments.size());
      if (fresh) c.fragments.emplace_back();
      c.fragments[it->second].push_back(static_cast<int>(k));
    }
  }
  return c;
}

}  // namespace dpiflow::dem
