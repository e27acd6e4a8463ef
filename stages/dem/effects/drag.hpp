// Fluid drag in a prescribed flow (one-way coupling, porosity 1):
//   F_d = 0.5 C_D rho_f (pi d^2 / 4) |u - v| (u - v),   Re = rho_f d |u - v| / mu_f
//   Di Felice 1994 (Int J Multiphase Flow 20:153) at eps = 1: C_D = (0.63 + 4.8 / sqrt(Re))^2
//   Schiller & Naumann 1933: C_D = 24/Re (1 + 0.15 Re^0.687) for Re < 1000, 0.44 above
//   optional Cunningham slip: F_d / Cc, Cc = 1 + Kn (1.257 + 0.4 exp(-1.1 / Kn)), Kn = 2 lambda / d
#pragma once
#include <type_traits>

#include "stages/dem/effects/body_force.hpp"

namespace dpiflow::dem {

class UniformFlow;
class LinearShearFlow;

enum class DragModel { DiFelice, SchillerNaumann };

// Drag coefficient at particle Reynolds number re (> 0).
double drag_coefficient(DragModel m, double re);
double cunningham_factor(double diameter, double mean_free_path);

class Drag : public BodyForce {
 public:
  Drag(std::shared_ptr<const FlowField> flow, DragModel model, bool cunningham, double mean_free_path);
  void apply(Particles& p, double t) override;
  // Drag force on a sphere of diameter d moving at v in a fluid moving at u.
  Vec3 force(double d, const Vec3& u, const Vec3& v) const;
  void use_lanes(int width) override { lanes_ = width; }

 private:
  // uniform and linear-shear flows: the flow velocity computed inline (no virtual call, no FlowSample)
  template <bool Shear, DragModel M>
  void apply_simple(Particles& p) const;
  // apply_simple<Shear, DiFelice> on particles i .. i+W-1 (W = 4, AVX2, or 8, AVX-512) of one diameter,
  // with that diameter's factors (drag_lanes.inc; fixed ones left alone); false (nothing changed) when they
  // are not all of diameter d
  template <bool Shear>
  [[gnu::target("avx2")]] bool di_felice_lanes(Particles& p, std::size_t i, double d, double re_per_s,
                                               double f_per_cd, double slip_f,
                                               std::integral_constant<int, 4>) const;
  template <bool Shear>
  [[gnu::target("avx512f,avx512dq")]] bool di_felice_lanes(Particles& p, std::size_t i, double d,
                                                           double re_per_s, double f_per_cd, double slip_f,
                                                           std::integral_constant<int, 8>) const;

  std::shared_ptr<const FlowField> flow_;
  const UniformFlow* uniform_ = nullptr;
  const LinearShearFlow* shear_ = nullptr;
  DragModel model_;
  bool cunningham_;
  double lambda_;
  int lanes_ = 0;  // the lane width, 0 = the scalar loop
};

std::unique_ptr<BodyForce> make_drag(const BodyForceOptions& o);

}  // namespace dpiflow::dem
