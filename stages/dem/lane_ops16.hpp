// Sixteen doubles at a time as two AVX-512 registers, for the force loop's lanes: lane_ops8.hpp's functions
// on pairs of registers (lanes 0-7 in `lo`, 8-15 in `hi`), under the same names in namespace lanes::w16, so
// that the code written once for every width (lane_kernel.inc, force_lanes.inc) compiles for it too. Each
// operation is applied to both halves side by side, so the two halves' chains of dependent square roots
// and divisions interleave instruction by instruction: the contact kernel is bound by those chains' latency
// rather than by the arithmetic's throughput, and a batch of sixteen keeps twice as many in flight as one of
// eight. The arithmetic per lane is lane_ops8.hpp's, so the bits are the same. Same target as lane_ops8.hpp.
#pragma once
#include "stages/dem/lane_ops8.hpp"
#if DPIFLOW_LANES
#include <algorithm>

namespace dpiflow::dem::lanes::w16 {

constexpr int W = 16;
struct V {
  __m512d lo, hi;
};
struct M {
  __mmask8 lo, hi;
};
struct I {  // sixteen 32-bit indices
  __m256i lo, hi;
};
constexpr int kAll = 0xFFFF;

#define DPIFLOW_W16_UNARY(name)              \
  DPIFLOW_AVX512 V name(V a) {               \
    return {w8::name(a.lo), w8::name(a.hi)}; \
  }
#define DPIFLOW_W16_BINARY(name)                         \
  DPIFLOW_AVX512 V name(V a, V b) {                      \
    return {w8::name(a.lo, b.lo), w8::name(a.hi, b.hi)}; \
  }
#define DPIFLOW_W16_COMPARE(name)                        \
  DPIFLOW_AVX512 M name(V a, V b) {                      \
    return {w8::name(a.lo, b.lo), w8::name(a.hi, b.hi)}; \
  }
#define DPIFLOW_W16_LOGIC(name)                          \
  DPIFLOW_AVX512 M name(M a, M b) {                      \
    return {w8::name(a.lo, b.lo), w8::name(a.hi, b.hi)}; \
  }

DPIFLOW_AVX512 V set1(double v) {
  const __m512d a = w8::set1(v);
  return {a, a};
}
DPIFLOW_AVX512 V zero() {
  return {w8::zero(), w8::zero()};
}
DPIFLOW_W16_BINARY(add)
DPIFLOW_W16_BINARY(sub)
DPIFLOW_W16_BINARY(mul)
DPIFLOW_W16_BINARY(div)
DPIFLOW_W16_UNARY(sqrt)
DPIFLOW_W16_UNARY(neg)
DPIFLOW_W16_UNARY(abs)
DPIFLOW_W16_COMPARE(gt)
DPIFLOW_W16_COMPARE(lt)
DPIFLOW_W16_COMPARE(le)
DPIFLOW_W16_COMPARE(nle)
DPIFLOW_W16_COMPARE(ngt)
DPIFLOW_W16_COMPARE(eq)
DPIFLOW_W16_COMPARE(ord)
DPIFLOW_W16_LOGIC(both)
DPIFLOW_W16_LOGIC(either)
DPIFLOW_W16_LOGIC(andnot)
#undef DPIFLOW_W16_UNARY
#undef DPIFLOW_W16_BINARY
#undef DPIFLOW_W16_COMPARE
#undef DPIFLOW_W16_LOGIC

// b where m is set, else a
DPIFLOW_AVX512 V pick(M m, V b, V a) {
  return {w8::pick(m.lo, b.lo, a.lo), w8::pick(m.hi, b.hi, a.hi)};
}
DPIFLOW_AVX512 M all_ones() {
  return {w8::all_ones(), w8::all_ones()};
}
DPIFLOW_AVX512 M mask(int bits) {
  return {w8::mask(bits & 0xFF), w8::mask((bits >> 8) & 0xFF)};
}
DPIFLOW_AVX512 int bits(M m) {
  return w8::bits(m.lo) | (w8::bits(m.hi) << 8);
}
DPIFLOW_AVX512 V dot(V a0, V a1, V a2, V b0, V b1, V b2) {
  return add(add(mul(a0, b0), mul(a1, b1)), mul(a2, b2));
}
DPIFLOW_AVX512 V load(const double* p) {
  return {w8::load(p), w8::load(p + 8)};
}
DPIFLOW_AVX512 void store(double* p, V a) {
  w8::store(p, a.lo);
  w8::store(p + 8, a.hi);
}
// Sixteen consecutive packed 3-vectors (48 doubles) into one register pair per component, and back.
DPIFLOW_AVX512 void load3(const double* p, V& x, V& y, V& z) {
  w8::load3(p, x.lo, y.lo, z.lo);
  w8::load3(p + 24, x.hi, y.hi, z.hi);
}
DPIFLOW_AVX512 void store3(double* p, V x, V y, V z) {
  w8::store3(p, x.lo, y.lo, z.lo);
  w8::store3(p + 24, x.hi, y.hi, z.hi);
}
DPIFLOW_AVX512 V gather(const double* p, I idx) {
  return {w8::gather(p, idx.lo), w8::gather(p, idx.hi)};
}
DPIFLOW_AVX512 void gather3(const double* p, I idx3, V& x, V& y, V& z) {
  w8::gather3(p, idx3.lo, x.lo, y.lo, z.lo);
  w8::gather3(p, idx3.hi, x.hi, y.hi, z.hi);
}
DPIFLOW_AVX512 I load_index(const int* i) {
  return {w8::load_index(i), w8::load_index(i + 8)};
}
DPIFLOW_AVX512 I times3(I i) {
  return {w8::times3(i.lo), w8::times3(i.hi)};
}
DPIFLOW_AVX512 I gather_int(const int* p, I idx) {
  return {w8::gather_int(p, idx.lo), w8::gather_int(p, idx.hi)};
}
DPIFLOW_AVX512 int eq_int(I a, I b) {
  return w8::eq_int(a.lo, b.lo) | (w8::eq_int(a.hi, b.hi) << 8);
}
DPIFLOW_AVX512 void store_index(int* p, I i) {
  w8::store_index(p, i.lo);
  w8::store_index(p + 8, i.hi);
}
DPIFLOW_AVX512 I set1_int(int v) {
  return {w8::set1_int(v), w8::set1_int(v)};
}
// The four doubles at each of r[0..15] as one register pair per component, and back.
DPIFLOW_AVX512 void rows(const double* const* r, V& x, V& y, V& z, V& w) {
  w8::rows(r, x.lo, y.lo, z.lo, w.lo);
  w8::rows(r + 8, x.hi, y.hi, z.hi, w.hi);
}
DPIFLOW_AVX512 void store_rows(double* const* r, V x, V y, V z, V w) {
  w8::store_rows(r, x.lo, y.lo, z.lo, w.lo);
  w8::store_rows(r + 8, x.hi, y.hi, z.hi, w.hi);
}
DPIFLOW_AVX512 void spill3(double (*out)[16], V a, V b, V c) {
  _mm512_storeu_pd(out[0], a.lo);
  _mm512_storeu_pd(out[0] + 8, a.hi);
  _mm512_storeu_pd(out[1], b.lo);
  _mm512_storeu_pd(out[1] + 8, b.hi);
  _mm512_storeu_pd(out[2], c.lo);
  _mm512_storeu_pd(out[2] + 8, c.hi);
}
// acc - v[0] - ... - v[15] and acc + v[0] + ... + v[15], in that order (the scalar loop's)
DPIFLOW_AVX512 double minus_in_order(double acc, V v) {
  return w8::minus_in_order(w8::minus_in_order(acc, v.lo), v.hi);
}
DPIFLOW_AVX512 double plus_in_order(double acc, V v) {
  return w8::plus_in_order(w8::plus_in_order(acc, v.lo), v.hi);
}
// the largest of the sixteen lanes (no NaN among them)
DPIFLOW_AVX512 double max_of(V v) {
  return std::max(w8::max_of(v.lo), w8::max_of(v.hi));
}

}  // namespace dpiflow::dem::lanes::w16
#endif
