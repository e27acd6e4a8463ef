// Four doubles at a time (AVX2) for the force loop's lanes (force_lanes.hpp): the arithmetic, compares and
// blends the lane kernel is written in, and the loads that turn four packed 3-vectors into one register per
// component. Every function is target("avx2") and always inlined, so that only the lanes' own functions,
// which the force loop calls where the CPU has AVX2, contain AVX2 code. Namespace lanes::w4 names the types
// of this width for the code written once for both widths (lane_kernel.inc, force_lanes.inc); the eight-lane
// twin is lane_ops8.hpp.
#pragma once
#if defined(__x86_64__) && defined(__GNUC__)
#define DPIFLOW_LANES 1
#include <immintrin.h>

#define DPIFLOW_AVX2 [[gnu::target("avx2"), gnu::always_inline]] inline
#define DPIFLOW_TARGET_AVX2 [[gnu::target("avx2")]]

namespace dpiflow::dem::lanes {

DPIFLOW_AVX2 __m256d set1(double v) {
  return _mm256_set1_pd(v);
}
DPIFLOW_AVX2 __m256d add(__m256d a, __m256d b) {
  return _mm256_add_pd(a, b);
}
DPIFLOW_AVX2 __m256d sub(__m256d a, __m256d b) {
  return _mm256_sub_pd(a, b);
}
DPIFLOW_AVX2 __m256d mul(__m256d a, __m256d b) {
  return _mm256_mul_pd(a, b);
}
DPIFLOW_AVX2 __m256d div(__m256d a, __m256d b) {
  return _mm256_div_pd(a, b);
}
DPIFLOW_AVX2 __m256d sqrt(__m256d a) {
  return _mm256_sqrt_pd(a);
}
DPIFLOW_AVX2 __m256d neg(__m256d a) {
  return _mm256_xor_pd(a, _mm256_set1_pd(-0.0));
}  // exact -a
// m ? b : a (m: all-ones lanes from a compare)
DPIFLOW_AVX2 __m256d pick(__m256d m, __m256d b, __m256d a) {
  return _mm256_blendv_pd(a, b, m);
}
DPIFLOW_AVX2 __m256d gt(__m256d a, __m256d b) {
  return _mm256_cmp_pd(a, b, _CMP_GT_OQ);
}  // a > b
DPIFLOW_AVX2 __m256d lt(__m256d a, __m256d b) {
  return _mm256_cmp_pd(a, b, _CMP_LT_OQ);
}  // a < b
DPIFLOW_AVX2 __m256d le(__m256d a, __m256d b) {
  return _mm256_cmp_pd(a, b, _CMP_LE_OQ);
}  // a <= b
DPIFLOW_AVX2 __m256d nle(__m256d a, __m256d b) {
  return _mm256_cmp_pd(a, b, _CMP_NLE_UQ);
}  // !(a <= b)
DPIFLOW_AVX2 __m256d eq(__m256d a, __m256d b) {
  return _mm256_cmp_pd(a, b, _CMP_EQ_OQ);
}  // a == b
DPIFLOW_AVX2 __m256d ngt(__m256d a, __m256d b) {
  return _mm256_cmp_pd(a, b, _CMP_NGT_UQ);
}  // !(a > b)
DPIFLOW_AVX2 __m256d ord(__m256d a, __m256d b) {
  return _mm256_cmp_pd(a, b, _CMP_ORD_Q);
}  // neither is NaN
DPIFLOW_AVX2 __m256d both(__m256d a, __m256d b) {
  return _mm256_and_pd(a, b);
}
DPIFLOW_AVX2 __m256d either(__m256d a, __m256d b) {
  return _mm256_or_pd(a, b);
}
DPIFLOW_AVX2 __m256d andnot(__m256d a, __m256d b) {
  return _mm256_andnot_pd(a, b);
}  // b and not a
DPIFLOW_AVX2 __m256d zero() {
  return _mm256_setzero_pd();
}
DPIFLOW_AVX2 __m256d abs(__m256d a) {
  return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a);
}
DPIFLOW_AVX2 __m256d load(const double* p) {
  return _mm256_loadu_pd(p);
}
DPIFLOW_AVX2 void store(double* p, __m256d a) {
  _mm256_storeu_pd(p, a);
}
DPIFLOW_AVX2 __m256d all_ones() {
  return _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
}
// lanes k with bit k of `bits` set
DPIFLOW_AVX2 __m256d mask(int bits) {
  return _mm256_castsi256_pd(
      _mm256_set_epi64x(bits & 8 ? -1 : 0, bits & 4 ? -1 : 0, bits & 2 ? -1 : 0, bits & 1 ? -1 : 0));
}
DPIFLOW_AVX2 int bits(__m256d m) {
  return _mm256_movemask_pd(m);
}
// (a0*b0 + a1*b1) + a2*b2, the scalar code's order
DPIFLOW_AVX2 __m256d dot(__m256d a0, __m256d a1, __m256d a2, __m256d b0, __m256d b1, __m256d b2) {
  return add(add(mul(a0, b0), mul(a1, b1)), mul(a2, b2));
}

// Four consecutive packed 3-vectors (12 doubles) into one register per component, and back.
DPIFLOW_AVX2 void load3(const double* p, __m256d& x, __m256d& y, __m256d& z) {
  const __m256d a = _mm256_loadu_pd(p), b = _mm256_loadu_pd(p + 4), c = _mm256_loadu_pd(p + 8);
  const __m256d t0 = _mm256_permute2f128_pd(a, b, 0x30);  // x0 y0 x2 y2
  const __m256d t1 = _mm256_permute2f128_pd(a, c, 0x21);  // z0 x1 z2 x3
  const __m256d t2 = _mm256_permute2f128_pd(b, c, 0x30);  // y1 z1 y3 z3
  x = _mm256_shuffle_pd(t0, t1, 0b1010);
  y = _mm256_shuffle_pd(t0, t2, 0b0101);
  z = _mm256_shuffle_pd(t1, t2, 0b1010);
}
DPIFLOW_AVX2 void store3(double* p, __m256d x, __m256d y, __m256d z) {
  const __m256d t0 = _mm256_shuffle_pd(x, y, 0b0000);  // x0 y0 x2 y2
  const __m256d t1 = _mm256_shuffle_pd(z, x, 0b1010);  // z0 x1 z2 x3
  const __m256d t2 = _mm256_shuffle_pd(y, z, 0b1111);  // y1 z1 y3 z3
  _mm256_storeu_pd(p, _mm256_permute2f128_pd(t0, t1, 0x20));
  _mm256_storeu_pd(p + 4, _mm256_permute2f128_pd(t2, t0, 0x30));
  _mm256_storeu_pd(p + 8, _mm256_permute2f128_pd(t1, t2, 0x31));
}
// p[idx[k]] (k = 0..3); the masked form, whose plain one leaves GCC 12 warning of an unset source register
DPIFLOW_AVX2 __m256d gather(const double* p, __m128i idx) {
  return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), p, idx, all_ones(), 8);
}
// The 3-vectors at p + idx3[k] (idx3 = 3 x the particle indices), one register per component.
DPIFLOW_AVX2 void gather3(const double* p, __m128i idx3, __m256d& x, __m256d& y, __m256d& z) {
  x = gather(p, idx3);
  y = gather(p + 1, idx3);
  z = gather(p + 2, idx3);
}
// The four doubles at each of four addresses (e.g. the spring and the next field of four contact histories)
// as one register per component, and back.
DPIFLOW_AVX2 void rows4(const double* r0, const double* r1, const double* r2, const double* r3, __m256d& x,
                        __m256d& y, __m256d& z, __m256d& w) {
  const __m256d h0 = _mm256_loadu_pd(r0), h1 = _mm256_loadu_pd(r1);
  const __m256d h2 = _mm256_loadu_pd(r2), h3 = _mm256_loadu_pd(r3);
  const __m256d u01 = _mm256_unpacklo_pd(h0, h1), v01 = _mm256_unpackhi_pd(h0, h1);
  const __m256d u23 = _mm256_unpacklo_pd(h2, h3), v23 = _mm256_unpackhi_pd(h2, h3);
  x = _mm256_permute2f128_pd(u01, u23, 0x20);
  y = _mm256_permute2f128_pd(v01, v23, 0x20);
  z = _mm256_permute2f128_pd(u01, u23, 0x31);
  w = _mm256_permute2f128_pd(v01, v23, 0x31);
}
DPIFLOW_AVX2 void store_rows4(double* r0, double* r1, double* r2, double* r3, __m256d x, __m256d y, __m256d z,
                              __m256d w) {
  const __m256d a = _mm256_unpacklo_pd(x, y), b = _mm256_unpackhi_pd(x, y);  // x0 y0 x2 y2, x1 y1 x3 y3
  const __m256d c = _mm256_unpacklo_pd(z, w), d = _mm256_unpackhi_pd(z, w);  // z0 w0 z2 w2, z1 w1 z3 w3
  _mm256_storeu_pd(r0, _mm256_permute2f128_pd(a, c, 0x20));
  _mm256_storeu_pd(r1, _mm256_permute2f128_pd(b, d, 0x20));
  _mm256_storeu_pd(r2, _mm256_permute2f128_pd(a, c, 0x31));
  _mm256_storeu_pd(r3, _mm256_permute2f128_pd(b, d, 0x31));
}

// The four doubles at each of r[0..3] as one register per component, and back (rows4, store_rows4).
DPIFLOW_AVX2 void rows(const double* const* r, __m256d& x, __m256d& y, __m256d& z, __m256d& w) {
  rows4(r[0], r[1], r[2], r[3], x, y, z, w);
}
DPIFLOW_AVX2 void store_rows(double* const* r, __m256d x, __m256d y, __m256d z, __m256d w) {
  store_rows4(r[0], r[1], r[2], r[3], x, y, z, w);
}
// four particle indices, and three times them (the offsets of their packed 3-vectors)
DPIFLOW_AVX2 __m128i load_index(const int* i) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(i));
}
DPIFLOW_AVX2 __m128i times3(__m128i i) {
  return _mm_add_epi32(_mm_add_epi32(i, i), i);
}
// p[idx[k]] of four 32-bit indices; the lanes where a and b are equal, as bits; v in every lane
DPIFLOW_AVX2 __m128i gather_int(const int* p, __m128i idx) {
  return _mm_mask_i32gather_epi32(_mm_setzero_si128(), p, idx, _mm_set1_epi32(-1), 4);
}
DPIFLOW_AVX2 int eq_int(__m128i a, __m128i b) {
  return _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(a, b)));
}
DPIFLOW_AVX2 void store_index(int* p, __m128i i) {
  _mm_storeu_si128(reinterpret_cast<__m128i*>(p), i);
}
DPIFLOW_AVX2 __m128i set1_int(int v) {
  return _mm_set1_epi32(v);
}
// The lanes of three registers into rows of out (out[c][k] = lane k of register c), for loops over the lanes.
DPIFLOW_AVX2 void spill3(double (*out)[4], __m256d a, __m256d b, __m256d c) {
  _mm256_storeu_pd(out[0], a);
  _mm256_storeu_pd(out[1], b);
  _mm256_storeu_pd(out[2], c);
}

// acc - v[0] - v[1] - v[2] - v[3] and acc + v[0] + ... + v[3], in that order (the scalar loop's)
DPIFLOW_AVX2 double minus_in_order(double acc, __m256d v) {
  const __m128d lo = _mm256_castpd256_pd128(v), hi = _mm256_extractf128_pd(v, 1);
  acc -= _mm_cvtsd_f64(lo);
  acc -= _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo));
  acc -= _mm_cvtsd_f64(hi);
  return acc - _mm_cvtsd_f64(_mm_unpackhi_pd(hi, hi));
}
DPIFLOW_AVX2 double plus_in_order(double acc, __m256d v) {
  const __m128d lo = _mm256_castpd256_pd128(v), hi = _mm256_extractf128_pd(v, 1);
  acc += _mm_cvtsd_f64(lo);
  acc += _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo));
  acc += _mm_cvtsd_f64(hi);
  return acc + _mm_cvtsd_f64(_mm_unpackhi_pd(hi, hi));
}
// the largest of the four lanes
DPIFLOW_AVX2 double max_of(__m256d v) {
  const __m128d m = _mm_max_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_max_sd(m, _mm_unpackhi_pd(m, m)));
}

}  // namespace dpiflow::dem::lanes

namespace dpiflow::dem::lanes::w4 {
using namespace dpiflow::dem::lanes;  // the functions above, for code that names this namespace
constexpr int W = 4;                  // lanes
using V = __m256d;                    // four doubles
using M = __m256d;                    // a lane mask: all-ones lanes from a compare
constexpr int kAll = 0xF;             // bits() of all lanes
}  // namespace dpiflow::dem::lanes::w4
#endif
