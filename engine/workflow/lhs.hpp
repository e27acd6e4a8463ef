// A seeded Latin hypercube with a documented generator (splitmix64), so that the design points, and with them
// the task keys, never depend on a library version. See docs/workflow.md ("latin_hypercube").
#pragma once
#include <cstdint>
#include <vector>

namespace dpiflow::wf {

// splitmix64 (Steele, Lea, Flood 2014; the reference code of Vigna's xoshiro page).
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)

 private:
  std::uint64_t state_;
};

// samples x dims unit-cube coordinates u[i][d] in [0, 1): for each dimension in order, a Fisher-Yates
// permutation p (for i = n-1 down to 1: j = next() % (i+1), swap p[i], p[j]) and then u[i][d] = (p[i] +
// uniform()) / n.
std::vector<std::vector<double>> latin_hypercube(std::size_t samples, std::size_t dims, std::uint64_t seed);

}  // namespace dpiflow::wf
