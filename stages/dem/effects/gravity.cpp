#include "stages/dem/effects/gravity.hpp"

#include <cstdint>

#include "stages/dem/lane_ops8.hpp"

namespace dpiflow::dem {

namespace {

#if DPIFLOW_LANES
// Particles [0, n8), n8 a multiple of 8: the scalar loop's f += m g on the free ones, eight at a time.
DPIFLOW_TARGET_AVX512 void gravity_lanes(double* f, const double* m, const std::uint8_t* fixed,
                                         std::size_t n8, const Vec3& g) {
  using namespace lanes::w8;
  const V g0 = set1(g.x()), g1 = set1(g.y()), g2 = set1(g.z());
  for (std::size_t i = 0; i < n8; i += 8) {
    const M free = _mm512_cmpeq_epi64_mask(
        _mm512_maskz_cvtepu8_epi64(static_cast<__mmask8>(0xFF),
                                   _mm_loadl_epi64(reinterpret_cast<const __m128i*>(fixed + i))),
        _mm512_set1_epi64(0));
    const V mi = load(m + i);
    V f0, f1, f2;
    load3(f + 3 * i, f0, f1, f2);
    store3(f + 3 * i, pick(free, add(f0, mul(mi, g0)), f0), pick(free, add(f1, mul(mi, g1)), f1),
           pick(free, add(f2, mul(mi, g2)), f2));
  }
}
#endif

}  // namespace

void Gravity::apply(Particles& p, double /*t*/) {
  const double g0 = g_.x(), g1 = g_.y(), g2 = g_.z();
  double* f = p.f.data()->data();
  const double* m = p.mass.data();
  const std::uint8_t* fixed = p.fixed.data();
  std::size_t start = 0;
#if DPIFLOW_LANES
  if (wide_) {
    start = p.size() - p.size() % 8;
    gravity_lanes(f, m, fixed, start, g_);
  }
#endif
  for (std::size_t i = start; i < p.size(); ++i) {
    if (fixed[i]) continue;
    f[3 * i] += m[i] * g0;
    f[3 * i + 1] += m[i] * g1;
    f[3 * i + 2] += m[i] * g2;
  }
}

double Gravity::potential(const Particles& p) const {
  double u = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.fixed[i]) u -= p.mass[i] * g_.dot(p.x[i]);
  return u;
}

std::unique_ptr<BodyForce> make_gravity(const BodyForceOptions& o) {
  return std::make_unique<Gravity>(o.gravity);
}

}  // namespace dpiflow::dem
