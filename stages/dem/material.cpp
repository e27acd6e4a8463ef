#include "stages/dem/material.hpp"

#include <cmath>
#include <numbers>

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
  derive(p);
  return p;
}

void MaterialTable::derive(PairParams& p) {
  p.jkr_c = std::sqrt(2 * std::numbers::pi * p.work / p.e_star);
  p.jkr_k = std::sqrt(8 * std::numbers::pi * p.work * p.e_star);
}

void MaterialTable::set_pair(int a, int b, const PairParams& p) {
  overrides_.push_back({{a, b}, p});
}

void MaterialTable::finalize() {
  const int n = size();
  n_ = n;
  pairs_.assign(static_cast<std::size_t>(n * n), PairParams{});
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      pairs_[static_cast<std::size_t>(a * n + b)] =
          combine(materials_[static_cast<std::size_t>(a)], materials_[static_cast<std::size_t>(b)]);
  for (const auto& [ab, p] : overrides_) {
    PairParams q = p;
    derive(q);
    pairs_[static_cast<std::size_t>(ab.first * n + ab.second)] = q;
    pairs_[static_cast<std::size_t>(ab.second * n + ab.first)] = q;
  }
}

}  // namespace dpiflow::dem
