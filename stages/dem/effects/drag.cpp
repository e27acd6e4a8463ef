#include "stages/dem/effects/drag.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <type_traits>

#include "stages/dem/effects/contact_state.hpp"
#include "stages/dem/flow/simple_flows.hpp"
#include "stages/dem/lane_ops8.hpp"

namespace dpiflow::dem {

namespace {

// drag_coefficient() for one model, inline in the particle loop (root(): the same value as std::sqrt)
template <DragModel M>
inline double coefficient(double re) {
  if constexpr (M == DragModel::DiFelice) {
    const double c = 0.63 + 4.8 / root(re);
    return c * c;
  } else {
    return re < 1000 ? 24.0 / re * (1 + 0.15 * std::pow(re, 0.687)) : 0.44;
  }
}
}  // namespace

double drag_coefficient(DragModel m, double re) {
  return m == DragModel::DiFelice ? coefficient<DragModel::DiFelice>(re)
                                  : coefficient<DragModel::SchillerNaumann>(re);
}

double cunningham_factor(double diameter, double mean_free_path) {
  const double kn = 2 * mean_free_path / diameter;
  return 1 + kn * (1.257 + 0.4 * std::exp(-1.1 / kn));
}

Drag::Drag(std::shared_ptr<const FlowField> flow, DragModel model, bool cunningham, double mean_free_path)
    : flow_(std::move(flow)), model_(model), cunningham_(cunningham), lambda_(mean_free_path) {
  uniform_ = dynamic_cast<const UniformFlow*>(flow_.get());
  shear_ = dynamic_cast<const LinearShearFlow*>(flow_.get());
}

Vec3 Drag::force(double d, const Vec3& u, const Vec3& v) const {
  const Vec3 slip = u - v;
  const double s = slip.norm();
  if (s <= 0) return Vec3::Zero();
  const double re = flow_->rho_f * d * s / flow_->mu_f;
  double f = 0.5 * drag_coefficient(model_, re) * flow_->rho_f * std::numbers::pi * d * d / 4 * s;
  if (cunningham_) f /= cunningham_factor(d, lambda_);
  return f * slip;
}

// force() on packed components (particles.hpp), the flow velocity of at() inline, the per-diameter factors
// computed once per size (one division less per particle: last-bit differences from force()).
template <bool Shear, DragModel M>
void Drag::apply_simple(Particles& p) const {
  const double rho = flow_->rho_f, mu = flow_->mu_f;
  const Vec3& uo = Shear ? shear_->u_outer() : uniform_->velocity();
  const double uo0 = uo.x(), uo1 = uo.y(), uo2 = uo.z();
  const double* x = p.x.data()->data();
  const double* v = p.v.data()->data();
  double* f = p.f.data()->data();
  const double* rad = p.radius.data();
  const std::uint8_t* fixed = p.fixed.data();
  const std::size_t n = p.size();
  // per diameter: rho d / mu (Re / |u - v|) and the force factor 0.5 rho pi d^2 / 4, recomputed when d
  // changes (particles of one size are mostly consecutive)
  double d_last = -1, re_per_s = 0, f_per_cd = 0, slip_f = 1;
  for (std::size_t i = 0; i < n; ++i) {
#if DPIFLOW_LANES
    // eight (or four) at a time when all are of the last diameter (the factors are then the same; the
    // lanes leave fixed particles alone)
    if constexpr (M == DragModel::DiFelice) {
      if (lanes_ == 8 && i + 8 <= n && d_last > 0 &&
          di_felice_lanes<Shear>(p, i, d_last, re_per_s, f_per_cd, slip_f,
                                 std::integral_constant<int, 8>{})) {
        i += 7;
        continue;
      }
      if (lanes_ >= 4 && i + 4 <= n && d_last > 0 &&
          di_felice_lanes<Shear>(p, i, d_last, re_per_s, f_per_cd, slip_f,
                                 std::integral_constant<int, 4>{})) {
        i += 3;
        continue;
      }
    }
#endif
    if (fixed[i]) continue;
    const double d = 2 * rad[i];
    if (d != d_last) {
      d_last = d;
      re_per_s = rho * d / mu;
      f_per_cd = 0.5 * rho * std::numbers::pi * d * d / 4;
      slip_f = cunningham_ ? 1.0 / cunningham_factor(d, lambda_) : 1.0;
    }
    double u0 = uo0, u1 = uo1, u2 = uo2;
    if constexpr (Shear) {
      const double k = shear_->profile(x + 3 * i);
      u0 *= k;
      u1 *= k;
      u2 *= k;
    }
    const double s0 = u0 - v[3 * i], s1 = u1 - v[3 * i + 1], s2 = u2 - v[3 * i + 2];
    const double ss = s0 * s0 + s1 * s1 + s2 * s2;
    if (ss <= 0) continue;
    const double s = root(ss);
    const double re = re_per_s * s;
    double fd = coefficient<M>(re) * f_per_cd * s;
    if (cunningham_) fd *= slip_f;
    f[3 * i] += fd * s0;
    f[3 * i + 1] += fd * s1;
    f[3 * i + 2] += fd * s2;
  }
}

#if DPIFLOW_LANES
#define DPIFLOW_LANE_NS w4
#define DPIFLOW_LANE_TARGET DPIFLOW_TARGET_AVX2
#include "stages/dem/effects/drag_lanes.inc"
#undef DPIFLOW_LANE_NS
#undef DPIFLOW_LANE_TARGET
#define DPIFLOW_LANE_NS w8
#define DPIFLOW_LANE_TARGET DPIFLOW_TARGET_AVX512
#include "stages/dem/effects/drag_lanes.inc"
#undef DPIFLOW_LANE_NS
#undef DPIFLOW_LANE_TARGET
#endif

void Drag::apply(Particles& p, double t) {
  const bool di_felice = model_ == DragModel::DiFelice;
  if (shear_)
    return di_felice ? apply_simple<true, DragModel::DiFelice>(p)
                     : apply_simple<true, DragModel::SchillerNaumann>(p);
  if (uniform_)
    return di_felice ? apply_simple<false, DragModel::DiFelice>(p)
                     : apply_simple<false, DragModel::SchillerNaumann>(p);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i]) continue;
    const FlowSample s = flow_->at(p.x[i], t);
    if (!s.fluid) continue;
    p.f[i] += force(2 * p.radius[i], s.u, p.v[i]);
  }
}

std::unique_ptr<BodyForce> make_drag(const BodyForceOptions& o) {
  if (!o.flow) throw std::invalid_argument("effect 'drag' needs a flow field (scene key `flow`)");
  DragModel m;
  if (o.drag_model == "di_felice")
    m = DragModel::DiFelice;
  else if (o.drag_model == "schiller_naumann")
    m = DragModel::SchillerNaumann;
  else
    throw std::invalid_argument("unknown drag model '" + o.drag_model + "' (di_felice or schiller_naumann)");
  return std::make_unique<Drag>(o.flow, m, o.cunningham, o.mean_free_path);
}

}  // namespace dpiflow::dem
