// The one table of effects, keyword -> what it adds (as LAMMPS registers its granular sub-models): a pair bit
// for the contact force loop, or a factory for a body force. Each effect lives in its own file next to this
// one.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "stages/dem/effects/body_force.hpp"

namespace dpiflow::dem {

struct EffectInfo {
  const char* keyword;
  unsigned bit;  // pair effect bit (effects/flags.hpp), 0 for a body force
  std::unique_ptr<BodyForce> (*make)(
      const BodyForceOptions&);  // body force factory, nullptr for pair effects
  const char* doc;
};

const std::vector<EffectInfo>& effect_table();
const EffectInfo* find_effect(const std::string& keyword);
std::vector<std::string> effect_keywords();

}  // namespace dpiflow::dem
