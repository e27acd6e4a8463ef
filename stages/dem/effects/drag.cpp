#include "stages/dem/effects/drag.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "stages/dem/effects/contact_state.hpp"
#include "stages/dem/flow/simple_flows.hpp"
#include "stages/dem/lane_ops.hpp"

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
    // four at a time when all four are free and of the last diameter (the factors are then the same)
    if constexpr (M == DragModel::DiFelice) {
      if (lanes_ && i + 4 <= n && d_last > 0 &&
          (fixed[i] | fixed[i + 1] | fixed[i + 2] | fixed[i + 3]) == 0 &&
          di_felice_lanes<Shear>(p, i, d_last, re_per_s, f_per_cd, slip_f)) {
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
// The scalar loop's arithmetic in its order per lane (the same bits): the profile's clamp as std::clamp, the
// lanes with |u - v| = 0 (ss <= 0) left alone.
template <bool Shear>
[[gnu::target("avx2")]] bool Drag::di_felice_lanes(Particles& p, std::size_t i, double d, double re_per_s,
                                                   double f_per_cd, double slip_f) const {
  using namespace lanes;
  const __m256d r = _mm256_loadu_pd(p.radius.data() + i);
  if (bits(eq(mul(set1(2.0), r), set1(d))) != 0xF) return false;
  const Vec3& uo = Shear ? shear_->u_outer() : uniform_->velocity();
  __m256d u0 = set1(uo.x()), u1 = set1(uo.y()), u2 = set1(uo.z());
  if constexpr (Shear) {
    const Vec3 &o = shear_->origin(), &nn = shear_->normal();
    __m256d x0, x1, x2;
    load3(p.x[0].data() + 3 * i, x0, x1, x2);
    const __m256d y = dot(sub(x0, set1(o.x())), sub(x1, set1(o.y())), sub(x2, set1(o.z())), set1(nn.x()),
                          set1(nn.y()), set1(nn.z()));
    const __m256d q = div(y, set1(shear_->thickness()));
    const __m256d zero = _mm256_setzero_pd(), one = set1(1.0);
    const __m256d k = pick(lt(q, zero), zero, pick(lt(one, q), one, q));  // std::clamp(q, 0, 1)
    u0 = mul(u0, k);
    u1 = mul(u1, k);
    u2 = mul(u2, k);
  }
  __m256d v0, v1, v2;
  load3(p.v[0].data() + 3 * i, v0, v1, v2);
  const __m256d s0 = sub(u0, v0), s1 = sub(u1, v1), s2 = sub(u2, v2);
  const __m256d ss = dot(s0, s1, s2, s0, s1, s2);
  const __m256d moving = nle(ss, _mm256_setzero_pd());
  const __m256d s = sqrt(ss);
  const __m256d re = mul(set1(re_per_s), s);
  const __m256d c = add(set1(0.63), div(set1(4.8), sqrt(re)));
  __m256d fd = mul(mul(mul(c, c), set1(f_per_cd)), s);
  if (cunningham_) fd = mul(fd, set1(slip_f));
  double* f = p.f[0].data() + 3 * i;
  __m256d f0, f1, f2;
  load3(f, f0, f1, f2);
  store3(f, pick(moving, add(f0, mul(fd, s0)), f0), pick(moving, add(f1, mul(fd, s1)), f1),
         pick(moving, add(f2, mul(fd, s2)), f2));
  return true;
}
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
