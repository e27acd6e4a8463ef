#include "engine/workflow/lhs.hpp"

#include <numeric>
#include <utility>

namespace dpiflow::wf {

std::vector<std::vector<double>> latin_hypercube(std::size_t samples, std::size_t dims, std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<std::vector<double>> u(samples, std::vector<double>(dims));
  std::vector<std::size_t> perm(samples);
  for (std::size_t d = 0; d < dims; ++d) {
    std::iota(perm.begin(), perm.end(), std::size_t{0});
    for (std::size_t i = samples; i-- > 1;) {
      const std::size_t j = static_cast<std::size_t>(rng.next() % (i + 1));
      std::swap(perm[i], perm[j]);
    }
    for (std::size_t i = 0; i < samples; ++i)
      u[i][d] = (static_cast<double>(perm[i]) + rng.uniform()) / static_cast<double>(samples);
  }
  return u;
}

}  // namespace dpiflow::wf
