#include "stages/dem/effects/turbulent_dispersion.hpp"

#include <cmath>
#include <limits>

namespace dpiflow::dem {

Xoshiro256::Xoshiro256(std::uint64_t seed) {
  std::uint64_t z = seed;
  for (auto& s : s_) {
    z += 0x9e3779b97f4a7c15ULL;
    std::uint64_t x = z;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    s = x ^ (x >> 31);
  }
}

std::uint64_t Xoshiro256::next() {
  auto rotl = [](std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Xoshiro256::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = uniform();
  while (u1 <= 0) u1 = uniform();
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1)), a = 6.283185307179586 * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

void TurbulentDispersion::renew(EddyState& s, const FlowSample& f, double tau_p, double slip,
                                Xoshiro256& rng) const {
  if (!(f.k > 0 && f.epsilon > 0)) {
    s.u_prime.setZero();
    s.time_left = std::numeric_limits<double>::infinity();
    return;
  }
  const double sigma = std::sqrt(2.0 * f.k / 3.0);
  s.u_prime = Eigen::Vector3d(sigma * rng.normal(), sigma * rng.normal(), sigma * rng.normal());
  const double te = lifetime_constant * f.k / f.epsilon;
  const double le = 0.16431676725154984 * std::pow(f.k, 1.5) / f.epsilon;
  double tc = std::numeric_limits<double>::infinity();
  if (slip > 0 && le < tau_p * slip) tc = -tau_p * std::log(1.0 - le / (tau_p * slip));
  s.time_left = std::min(te, tc);
}

}  // namespace dpiflow::dem
