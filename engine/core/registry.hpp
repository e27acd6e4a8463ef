// The one table of stages, keyword -> declaration (as LAMMPS registers its styles).
#pragma once
#include <map>
#include <string>
#include <vector>

#include "engine/core/stage.hpp"

namespace dpiflow {

class StageRegistry {
 public:
  void add(StageSpec spec);                              // throws std::logic_error on a duplicate name
  const StageSpec* find(const std::string& name) const;  // nullptr if unknown
  std::vector<std::string> names() const;
  // The nearest known name (Damerau-Levenshtein), for "did you mean" hints; "" if none is close.
  std::string suggest(const std::string& name) const;

 private:
  std::map<std::string, StageSpec> stages_;
};

// Edit distance used for every "did you mean" hint.
std::size_t edit_distance(const std::string& a, const std::string& b);
// The candidate nearest to `word` within a distance that makes sense for its length; "" if none.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace dpiflow
