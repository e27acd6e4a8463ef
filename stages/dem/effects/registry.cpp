#include "stages/dem/effects/registry.hpp"

#include "stages/dem/effects/drag.hpp"
#include "stages/dem/effects/flags.hpp"
#include "stages/dem/effects/gravity.hpp"

namespace dpiflow::dem {

const std::vector<EffectInfo>& effect_table() {
  static const std::vector<EffectInfo> table = {
      {"hertz", kHertz, nullptr, "Hertz elastic normal force (hertz.hpp)"},
      {"jkr", kJkr, nullptr, "JKR adhesive elastic contact, alternative to hertz + vdw (jkr.hpp)"},
      {"damping", kDamping, nullptr, "nonlinear viscous normal damping, Yu form (damping.hpp)"},
      {"mindlin", kMindlin, nullptr,
       "Mindlin-Deresiewicz tangential force with Coulomb sliding (mindlin.hpp)"},
      {"rolling", kRolling, nullptr, "rolling friction torque (rolling.hpp)"},
      {"vdw", kVdw, nullptr, "van der Waals from Hamaker constants, h_min and cut-off (vdw.hpp)"},
      {"gravity", 0, &make_gravity, "gravity (gravity.hpp)"},
      {"drag", 0, &make_drag, "fluid drag, Di Felice or Schiller-Naumann, optional Cunningham (drag.hpp)"},
  };
  return table;
}

const EffectInfo* find_effect(const std::string& keyword) {
  for (const auto& e : effect_table())
    if (keyword == e.keyword) return &e;
  return nullptr;
}

std::vector<std::string> effect_keywords() {
  std::vector<std::string> k;
  for (const auto& e : effect_table()) k.emplace_back(e.keyword);
  return k;
}

}  // namespace dpiflow::dem
