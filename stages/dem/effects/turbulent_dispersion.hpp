// Turbulent dispersion by eddy interaction (discrete random walk; Gosman & Ioannides 1983): a carrier meets a
// sequence of eddies, each with an isotropic Gaussian velocity fluctuation u' of rms sqrt(2k/3) that lasts
// the shorter of the eddy lifetime T_e = C_T k/epsilon and the crossing time t_c = -tau_p ln(1 - L_e / (tau_p
// |u - v|)), L_e = C_mu^0.75 k^1.5 / epsilon. The carrier sees u + u'. A scene that does not name this effect
// never calls it.
#pragma once
#include <cstdint>

#include <Eigen/Core>

#include "stages/dem/flow/flow_field.hpp"

namespace dpiflow::dem {

// Small, fast, portable generator (xoshiro256**, seeded through splitmix64): the same seed gives the same
// sequence on every platform, which std::normal_distribution does not promise.
class Xoshiro256 {
 public:
  explicit Xoshiro256(std::uint64_t seed = 1);
  std::uint64_t next();
  double uniform() { return (next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal();                                         // N(0, 1), Box-Muller

 private:
  std::uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0;
};

struct EddyState {
  Eigen::Vector3d u_prime = Eigen::Vector3d::Zero();
  double time_left = 0;  // s until the next eddy
};

struct TurbulentDispersion {
  double lifetime_constant = 0.3;  // C_T in T_e = C_T k / epsilon (physics-stage2: lifetime ~ 0.3 k/eps)
  // Draw the next eddy for a carrier with relaxation time tau_p and slip speed |u - v|.
  void renew(EddyState& s, const FlowSample& f, double tau_p, double slip, Xoshiro256& rng) const;
};

}  // namespace dpiflow::dem
