// Classification of the drug particles of an impact (docs/physics-stage1.md section 5, steps 6-7): union-find
// over drug-drug and drug-carrier links (gap <= h_link). A drug connected to the carrier is residue (R);
// else, a drug whose cluster touches a wall is deposited (D); else it belongs to an airborne fragment (A).
// Priority carrier > wall. Hysteresis: a link made at one sample holds until the gap exceeds h_link +
// hysteresis, so a particle flickering at the link distance does not change class at every sample.
#pragma once
#include <cstdint>
#include <unordered_set>
#include <vector>

#include "stages/dem/system.hpp"

namespace dpiflow::dem {

enum class DrugClass : std::uint8_t { Residue = 0, Deposited = 1, Airborne = 2 };

struct Classification {
  std::vector<DrugClass> cls;               // per drug (index into the drug list)
  std::vector<std::vector<int>> fragments;  // airborne clusters, drug indices
  int n_residue = 0, n_deposited = 0, n_airborne = 0;
};

class Classifier {
 public:
  // carrier: particle index of the carrier; drugs: particle indices of the drug particles.
  Classifier(int carrier, std::vector<int> drugs, double h_link, double hysteresis)
      : carrier_(carrier), drugs_(std::move(drugs)), h_link_(h_link), h_unlink_(h_link + hysteresis) {}
  Classification classify(const System& s);
  const std::vector<int>& drugs() const { return drugs_; }

 private:
  int carrier_;
  std::vector<int> drugs_;
  double h_link_, h_unlink_;
  std::unordered_set<std::uint64_t> linked_;  // links of the previous sample (pair keys; wall: j = -1 - wall)
};

}  // namespace dpiflow::dem
