// Velocity Verlet four particles at a time (AVX2 lanes), for System::step where the CPU has AVX2 (`lanes_`):
// the scalar loops' arithmetic in the same order per lane, so the same bits. Included by system.cpp only.
#pragma once
#include "stages/dem/lane_ops.hpp"
#if DPIFLOW_LANES
#include <cstddef>

#include "stages/dem/system.hpp"

namespace dpiflow::dem {

// Half a kick of particles i .. i+3: v += (dt/2) f/m, w += (dt/2) t/I; returns the new v in v0, v1, v2.
[[gnu::target("avx2"), gnu::always_inline]] inline void half_kick(Particles& P, std::size_t i, __m256d hdt,
                                                                  __m256d& v0, __m256d& v1, __m256d& v2) {
  using namespace lanes;
  const std::size_t o = 3 * i;
  double* v = P.v[0].data() + o;
  double* w = P.w[0].data() + o;
  const __m256d a = mul(hdt, _mm256_loadu_pd(P.inv_mass.data() + i));
  const __m256d b = mul(hdt, _mm256_loadu_pd(P.inv_inertia.data() + i));
  __m256d f0, f1, f2, w0, w1, w2, t0, t1, t2;
  load3(v, v0, v1, v2);
  load3(P.f[0].data() + o, f0, f1, f2);
  v0 = add(v0, mul(a, f0));
  v1 = add(v1, mul(a, f1));
  v2 = add(v2, mul(a, f2));
  store3(v, v0, v1, v2);
  load3(w, w0, w1, w2);
  load3(P.t[0].data() + o, t0, t1, t2);
  store3(w, add(w0, mul(b, t0)), add(w1, mul(b, t1)), add(w2, mul(b, t2)));
}

// Particles [0, n4), n4 a multiple of 4: the first half-kick, the drift, and the forces and torques cleared.
[[gnu::target("avx2")]] inline void kick_drift_lanes(Particles& P, std::size_t n4, double hdt, double dt) {
  using namespace lanes;
  const __m256d h = set1(hdt), d = set1(dt), zero = _mm256_setzero_pd();
  for (std::size_t i = 0; i < n4; i += 4) {
    const std::size_t o = 3 * i;
    __m256d v0, v1, v2, x0, x1, x2;
    half_kick(P, i, h, v0, v1, v2);
    double* x = P.x[0].data() + o;
    load3(x, x0, x1, x2);
    store3(x, add(x0, mul(d, v0)), add(x1, mul(d, v1)), add(x2, mul(d, v2)));
    store3(P.f[0].data() + o, zero, zero, zero);
    store3(P.t[0].data() + o, zero, zero, zero);
  }
}

// Particles [0, n4): the second half-kick; returns the largest |v|^2 (0 if none) when `track`. Every |v|^2 is
// >= +0, so the largest is the same in any order; a NaN is passed over, as std::max(m, NaN) = m does.
[[gnu::target("avx2")]] inline double kick_lanes(Particles& P, std::size_t n4, double hdt, bool track) {
  using namespace lanes;
  const __m256d h = set1(hdt);
  __m256d m = _mm256_setzero_pd();
  for (std::size_t i = 0; i < n4; i += 4) {
    __m256d v0, v1, v2;
    half_kick(P, i, h, v0, v1, v2);
    if (track) {
      const __m256d s = dot(v0, v1, v2, v0, v1, v2);
      m = pick(gt(s, m), s, m);  // (m < s) ? s : m, lane-wise; false for NaN
    }
  }
  return track ? max_of(m) : 0.0;
}

}  // namespace dpiflow::dem
#endif
