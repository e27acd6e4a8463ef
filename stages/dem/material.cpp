#include "stages/dem/material.hpp"

#include <cmath>

namespace dpiflow::dem {

int MaterialTable::add(const Material& m) {
  materials_.push_back(m);
  return size() - 1;
}

int MaterialTable::find(const std::string& name) const {
  for (int i = 0; i < size(); ++i)
    if (materials_[static_cast<std::size_t>(i)].name == name) return i;
  return -1;
}

PairParams MaterialTable::combine(const Material& a, const Material& b) {
  PairParams p;
  p.e_star = 1.0 / ((1 - a.poisson * a.poisson) / a.youngs + (1 - b.poisson * b.poisson) / b.youngs);
  p.g_star = 1.0 / ((2 - a.poisson) / a.shear_modulus() + (2 - b.poisson) / b.shear_modulus());
  p.mu_s = 0.5 * (a.friction + b.friction);
  p.mu_r = 0.5 * (a.rolling + b.rolling);
  p.c_n = 0.5 * (a.damping_n + b.damping_n);
  p.c_t = 0.5 * (a.damping_t + b.damping_t);
  p.hamaker = std::sqrt(a.hamaker * b.hamaker);
  p.work = 2 * std::sqrt(a.surface_energy * b.surface_energy);
  p.jkr_c = std::sqrt(2 * 3.141592653589793 * p.work / p.e_star);
  return p;
}

void MaterialTable::set_pair(int a, int b, const PairParams& p) {
  overrides_.push_back({{a, b}, p});
}

void MaterialTable::finalize() {
  const int n = size();
  pairs_.assign(static_cast<std::size_t>(n * n), PairParams{});
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      pairs_[static_cast<std::size_t>(a * n + b)] =
          combine(materials_[static_cast<std::size_t>(a)], materials_[static_cast<std::size_t>(b)]);
  for (const auto& [ab, p] : overrides_) {
    pairs_[static_cast<std::size_t>(ab.first * n + ab.second)] = p;
    pairs_[static_cast<std::size_t>(ab.second * n + ab.first)] = p;
  }
}

}  // namespace dpiflow::dem
