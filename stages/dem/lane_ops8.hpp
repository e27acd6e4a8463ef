// Eight doubles at a time (AVX-512) for the force loop's lanes: lane_ops.hpp's functions for registers of
// eight, under the same names in namespace lanes::w8, so that the code written once for both widths
// (lane_kernel.inc, force_lanes.inc) compiles for either. Lane masks are __mmask8 (bit k = lane k). Every
// function is target("avx512f,avx512dq") and always inlined; the force loop takes these lanes only where
// the CPU has both (System::init). Loads and stores of packed 3-vectors and of contact histories go through
// the four-lane forms, one half at a time.
#pragma once
#include "stages/dem/lane_ops.hpp"
#if DPIFLOW_LANES

#define DPIFLOW_AVX512 [[gnu::target("avx512f,avx512dq"), gnu::always_inline]] inline
#define DPIFLOW_TARGET_AVX512 [[gnu::target("avx512f,avx512dq")]]

namespace dpiflow::dem::lanes::w8 {

constexpr int W = 8;
using V = __m512d;
using M = __mmask8;
constexpr int kAll = 0xFF;

DPIFLOW_AVX512 V set1(double v) {
  return _mm512_set1_pd(v);
}
DPIFLOW_AVX512 V zero() {
  return _mm512_setzero_pd();
}
DPIFLOW_AVX512 V add(V a, V b) {
  return _mm512_add_pd(a, b);
}
DPIFLOW_AVX512 V sub(V a, V b) {
  return _mm512_sub_pd(a, b);
}
DPIFLOW_AVX512 V mul(V a, V b) {
  return _mm512_mul_pd(a, b);
}
DPIFLOW_AVX512 V div(V a, V b) {
  return _mm512_div_pd(a, b);
}
// The masked forms, all lanes set, here and below: the plain ones take their unused source from
// _mm512_undefined_pd(), which GCC 12 warns of as uninitialised.
DPIFLOW_AVX512 V sqrt(V a) {
  return _mm512_mask_sqrt_pd(a, static_cast<__mmask8>(0xFF), a);
}
// max and min as VMAXPD and VMINPD: where either is NaN, b
DPIFLOW_AVX512 V maximum(V a, V b) {
  return _mm512_mask_max_pd(a, static_cast<__mmask8>(0xFF), a, b);
}
DPIFLOW_AVX512 V minimum(V a, V b) {
  return _mm512_mask_min_pd(a, static_cast<__mmask8>(0xFF), a, b);
}
DPIFLOW_AVX512 V neg(V a) {
  return _mm512_xor_pd(a, _mm512_set1_pd(-0.0));
}  // exact -a
DPIFLOW_AVX512 V abs(V a) {
  return _mm512_andnot_pd(_mm512_set1_pd(-0.0), a);
}
// m ? b : a
DPIFLOW_AVX512 V pick(M m, V b, V a) {
  return _mm512_mask_blend_pd(m, a, b);
}
DPIFLOW_AVX512 M gt(V a, V b) {
  return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ);
}
DPIFLOW_AVX512 M lt(V a, V b) {
  return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ);
}
DPIFLOW_AVX512 M le(V a, V b) {
  return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ);
}
DPIFLOW_AVX512 M nle(V a, V b) {
  return _mm512_cmp_pd_mask(a, b, _CMP_NLE_UQ);
}
DPIFLOW_AVX512 M ngt(V a, V b) {
  return _mm512_cmp_pd_mask(a, b, _CMP_NGT_UQ);
}
DPIFLOW_AVX512 M eq(V a, V b) {
  return _mm512_cmp_pd_mask(a, b, _CMP_EQ_OQ);
}
DPIFLOW_AVX512 M ord(V a, V b) {
  return _mm512_cmp_pd_mask(a, b, _CMP_ORD_Q);
}
DPIFLOW_AVX512 M both(M a, M b) {
  return static_cast<M>(a & b);
}
DPIFLOW_AVX512 M either(M a, M b) {
  return static_cast<M>(a | b);
}
DPIFLOW_AVX512 M andnot(M a, M b) {
  return static_cast<M>(~a & b);
}  // b and not a
DPIFLOW_AVX512 M all_ones() {
  return static_cast<M>(0xFF);
}
DPIFLOW_AVX512 M mask(int bits) {
  return static_cast<M>(bits);
}
DPIFLOW_AVX512 int bits(M m) {
  return m;
}
DPIFLOW_AVX512 V dot(V a0, V a1, V a2, V b0, V b1, V b2) {
  return add(add(mul(a0, b0), mul(a1, b1)), mul(a2, b2));
}
DPIFLOW_AVX512 V load(const double* p) {
  return _mm512_loadu_pd(p);
}
DPIFLOW_AVX512 void store(double* p, V a) {
  _mm512_storeu_pd(p, a);
}

// two halves of four lanes into one register, and back
DPIFLOW_AVX512 V join(__m256d lo, __m256d hi) {
  const V a = _mm512_castpd256_pd512(lo);
  return _mm512_mask_insertf64x4(a, static_cast<__mmask8>(0xFF), a, hi, 1);
}
DPIFLOW_AVX512 __m256d low(V a) {
  return _mm512_mask_extractf64x4_pd(_mm256_setzero_pd(), static_cast<__mmask8>(0xF), a, 0);
}
DPIFLOW_AVX512 __m256d high(V a) {
  return _mm512_mask_extractf64x4_pd(_mm256_setzero_pd(), static_cast<__mmask8>(0xF), a, 1);
}

// Eight consecutive packed 3-vectors (24 doubles) into one register per component, and back.
DPIFLOW_AVX512 void load3(const double* p, V& x, V& y, V& z) {
  __m256d x0, y0, z0, x1, y1, z1;
  lanes::load3(p, x0, y0, z0);
  lanes::load3(p + 12, x1, y1, z1);
  x = join(x0, x1);
  y = join(y0, y1);
  z = join(z0, z1);
}
DPIFLOW_AVX512 void store3(double* p, V x, V y, V z) {
  lanes::store3(p, low(x), low(y), low(z));
  lanes::store3(p + 12, high(x), high(y), high(z));
}
DPIFLOW_AVX512 V gather(const double* p, __m256i idx) {
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), static_cast<__mmask8>(0xFF), idx, p, 8);
}
DPIFLOW_AVX512 void gather3(const double* p, __m256i idx3, V& x, V& y, V& z) {
  x = gather(p, idx3);
  y = gather(p + 1, idx3);
  z = gather(p + 2, idx3);
}
DPIFLOW_AVX512 __m256i load_index(const int* i) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(i));
}
DPIFLOW_AVX512 __m256i times3(__m256i i) {
  return _mm256_add_epi32(_mm256_add_epi32(i, i), i);
}
DPIFLOW_AVX512 __m256i gather_int(const int* p, __m256i idx) {
  return _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), p, idx, _mm256_set1_epi32(-1), 4);
}
DPIFLOW_AVX512 int eq_int(__m256i a, __m256i b) {
  return _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(a, b)));
}
DPIFLOW_AVX512 void store_index(int* p, __m256i i) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), i);
}
DPIFLOW_AVX512 __m256i set1_int(int v) {
  return _mm256_set1_epi32(v);
}
// The four doubles at each of r[0..7] as one register per component, and back.
DPIFLOW_AVX512 void rows(const double* const* r, V& x, V& y, V& z, V& w) {
  __m256d x0, y0, z0, w0, x1, y1, z1, w1;
  lanes::rows4(r[0], r[1], r[2], r[3], x0, y0, z0, w0);
  lanes::rows4(r[4], r[5], r[6], r[7], x1, y1, z1, w1);
  x = join(x0, x1);
  y = join(y0, y1);
  z = join(z0, z1);
  w = join(w0, w1);
}
DPIFLOW_AVX512 void store_rows(double* const* r, V x, V y, V z, V w) {
  lanes::store_rows4(r[0], r[1], r[2], r[3], low(x), low(y), low(z), low(w));
  lanes::store_rows4(r[4], r[5], r[6], r[7], high(x), high(y), high(z), high(w));
}
DPIFLOW_AVX512 void spill3(double (*out)[8], V a, V b, V c) {
  _mm512_storeu_pd(out[0], a);
  _mm512_storeu_pd(out[1], b);
  _mm512_storeu_pd(out[2], c);
}
// acc - v[0] - ... - v[7] and acc + v[0] + ... + v[7], in that order (the scalar loop's)
DPIFLOW_AVX512 double minus_in_order(double acc, V v) {
  return lanes::minus_in_order(lanes::minus_in_order(acc, low(v)), high(v));
}
DPIFLOW_AVX512 double plus_in_order(double acc, V v) {
  return lanes::plus_in_order(lanes::plus_in_order(acc, low(v)), high(v));
}
// the largest of the eight lanes (no NaN among them)
DPIFLOW_AVX512 double max_of(V v) {
  return lanes::max_of(_mm256_max_pd(low(v), high(v)));
}

}  // namespace dpiflow::dem::lanes::w8
#endif
