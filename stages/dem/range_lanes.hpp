// The force loop's range passes eight at a time (AVX-512): which pairs of the Verlet list, and which
// particles around each large body, are within their interaction range this step. Included by force_loop.hpp
// only; taken where the force loop's lanes are eight wide (System::init, `lanes_`).
#pragma once
#include "stages/dem/lane_ops8.hpp"
#if DPIFLOW_LANES
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace dpiflow::dem::lanes::w8 {

// Pairs k = 0 .. n8 - 1 (n8 a multiple of eight) of the list (pi, pj, cut2 = the squared centre distance
// within which the pair interacts; x the packed positions of np particles): the in-range entries' indices
// appended to near in list order, as the scalar pass does ((d0 d0 + d1 d1) + d2 d2 <= cut2, the same bits).
// was_near[k] (1 = in range at the last pass) is updated; the entries that were near and are not now go to
// gone, for the caller to release their histories if live. Returns the number of in-range entries; *n_gone is
// set.
[[gnu::target("avx512f,avx512dq,avx512vl,bmi2")]] inline std::size_t range_pass(
    const int* pi, const int* pj, const double* cut2, const double* x, std::size_t np, std::size_t n8,
    int* near, std::uint8_t* was_near, int* gone, std::size_t* n_gone) {
  std::size_t nn = 0, ng = 0;
  const __m256i step = _mm256_set1_epi32(8);
  __m256i k8 = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (std::size_t k = 0; k < n8; k += 8) {
    V xi0, xi1, xi2, xj0, xj1, xj2, unused;
    int last = pi[k + 7];  // pi ascends: the largest i
    for (int l = 0; l < 8; ++l) last = last > pj[k + l] ? last : pj[k + l];
    if (static_cast<std::size_t>(last) + 1 < np) {
      // four doubles at each position, the fourth (the next particle's) unused: none past the array
      const double *ri[8], *rj[8];
      for (int l = 0; l < 8; ++l) {
        ri[l] = x + 3 * static_cast<std::size_t>(pi[k + l]);
        rj[l] = x + 3 * static_cast<std::size_t>(pj[k + l]);
      }
      rows(ri, xi0, xi1, xi2, unused);
      rows(rj, xj0, xj1, xj2, unused);
    } else {
      gather3(x, times3(load_index(pi + k)), xi0, xi1, xi2);
      gather3(x, times3(load_index(pj + k)), xj0, xj1, xj2);
    }
    const V d0 = sub(xi0, xj0), d1 = sub(xi1, xj1), d2 = sub(xi2, xj2);
    const M in = le(dot(d0, d1, d2, d0, d1, d2), load(cut2 + k));
    _mm256_mask_compressstoreu_epi32(near + nn, in, k8);
    nn += static_cast<std::size_t>(__builtin_popcount(in));
    std::uint64_t w;
    std::memcpy(&w, was_near + k, 8);
    const auto was = static_cast<unsigned>(_pext_u64(w, 0x0101010101010101ull));
    for (unsigned left = was & ~static_cast<unsigned>(in) & 0xFFu; left; left &= left - 1)
      gone[ng++] = static_cast<int>(k) + __builtin_ctz(left);
    w = _pdep_u64(in, 0x0101010101010101ull);
    std::memcpy(was_near + k, &w, 8);
    k8 = _mm256_add_epi32(k8, step);
  }
  *n_gone = ng;
  return nn;
}

// The carrier loop's range pass eight particles at a time: particles i = 0 .. n8 - 1 (n8 a multiple of
// eight) within range of the large body (centre c, radius rl, index self), as the scalar pass tests it
// (!(dd > lim lim), dd = (d0 d0 + d1 d1) + d2 d2, lim = (r_i + rl) + range: the same bits), appended to near
// in order unless skip[i] (embedded) or i = self. was_near[i] (1 = in range at the last pass) is updated;
// those that were in range and are not now go to gone, for the caller to release their histories if live.
// Returns the number listed; *n_gone is set.
[[gnu::target("avx512f,avx512dq,avx512vl,bmi2")]] inline std::size_t carrier_range_pass(
    const double* x, const double* rad, const std::uint8_t* skip, std::size_t n8, const double* c, double rl,
    double range, std::size_t self, int* near, std::uint8_t* was_near, int* gone, std::size_t* n_gone) {
  std::size_t nn = 0, ng = 0;
  const __m256i step = _mm256_set1_epi32(8);
  __m256i i8 = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const V c0 = set1(c[0]), c1 = set1(c[1]), c2 = set1(c[2]), vrl = set1(rl), vrange = set1(range);
  for (std::size_t i = 0; i < n8; i += 8) {
    V x0, x1, x2;
    load3(x + 3 * i, x0, x1, x2);
    const V d0 = sub(x0, c0), d1 = sub(x1, c1), d2 = sub(x2, c2);
    const V lim = add(add(load(rad + i), vrl), vrange);
    const M in = ngt(dot(d0, d1, d2, d0, d1, d2), mul(lim, lim));
    std::uint64_t w;
    std::memcpy(&w, skip + i, 8);
    unsigned keep = static_cast<unsigned>(in) & ~static_cast<unsigned>(_pext_u64(w, 0x0101010101010101ull));
    if (self - i < 8) keep &= ~(1u << (self - i));
    _mm256_mask_compressstoreu_epi32(near + nn, static_cast<__mmask8>(keep), i8);
    nn += static_cast<std::size_t>(__builtin_popcount(keep & 0xFFu));
    std::memcpy(&w, was_near + i, 8);
    const auto was = static_cast<unsigned>(_pext_u64(w, 0x0101010101010101ull));
    for (unsigned left = was & ~static_cast<unsigned>(in) & 0xFFu; left; left &= left - 1)
      gone[ng++] = static_cast<int>(i) + __builtin_ctz(left);
    w = _pdep_u64(in, 0x0101010101010101ull);
    std::memcpy(was_near + i, &w, 8);
    i8 = _mm256_add_epi32(i8, step);
  }
  *n_gone = ng;
  return nn;
}

// The bits of the eight bytes at p that are not zero (bit k = byte k), for flags that may hold any nonzero
// value.
[[gnu::target("avx512f,avx512dq,avx512vl,bmi2")]] inline unsigned nonzero_bytes(const std::uint8_t* p) {
  std::uint64_t b;
  std::memcpy(&b, p, 8);
  const std::uint64_t high =
      (b | ((b & 0x7F7F7F7F7F7F7F7Full) + 0x7F7F7F7F7F7F7F7Full)) & 0x8080808080808080ull;
  return static_cast<unsigned>(_pext_u64(high, 0x8080808080808080ull));
}

// The plane wall loop's range pass eight particles at a time: particles i = 0 .. n8 - 1 (n8 a multiple of
// eight) not fixed whose gap to the plane (point pp, unit normal pn) is within range, as the scalar loop
// tests it (gap = ((x0 - p0) n0 + (x1 - p1) n1) + (x2 - p2) n2 - r_i, not gap > range: the same bits),
// appended to near in order. was_near[i] = 0 where the particle was out of range and not fixed at the last
// pass (then it holds no live history), else 1; those not fixed that were 1 and are out of range now go
// to gone, for the caller to release their histories if live. Returns the number listed; *n_gone is set.
[[gnu::target("avx512f,avx512dq,avx512vl,bmi2")]] inline std::size_t wall_range_pass(
    const double* x, const double* rad, const std::uint8_t* fixed, std::size_t n8, const double* pp,
    const double* pn, double range, int* near, std::uint8_t* was_near, int* gone, std::size_t* n_gone) {
  std::size_t nn = 0, ng = 0;
  const __m256i step = _mm256_set1_epi32(8);
  __m256i i8 = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const V p0 = set1(pp[0]), p1 = set1(pp[1]), p2 = set1(pp[2]);
  const V n0 = set1(pn[0]), n1 = set1(pn[1]), n2 = set1(pn[2]), vrange = set1(range);
  for (std::size_t i = 0; i < n8; i += 8) {
    V x0, x1, x2;
    load3(x + 3 * i, x0, x1, x2);
    const V gap =
        sub(add(add(mul(sub(x0, p0), n0), mul(sub(x1, p1), n1)), mul(sub(x2, p2), n2)), load(rad + i));
    const unsigned fix = nonzero_bytes(fixed + i);
    const unsigned out = static_cast<unsigned>(gt(gap, vrange)) & ~fix & 0xFFu;
    const unsigned keep = ~static_cast<unsigned>(gt(gap, vrange)) & ~fix & 0xFFu;
    _mm256_mask_compressstoreu_epi32(near + nn, static_cast<__mmask8>(keep), i8);
    nn += static_cast<std::size_t>(__builtin_popcount(keep));
    std::uint64_t w;
    std::memcpy(&w, was_near + i, 8);
    const auto was = static_cast<unsigned>(_pext_u64(w, 0x0101010101010101ull));
    for (unsigned left = was & out; left; left &= left - 1)
      gone[ng++] = static_cast<int>(i) + __builtin_ctz(left);
    w = _pdep_u64(~out & 0xFFu, 0x0101010101010101ull);
    std::memcpy(was_near + i, &w, 8);
    i8 = _mm256_add_epi32(i8, step);
  }
  *n_gone = ng;
  return nn;
}

}  // namespace dpiflow::dem::lanes::w8
#endif
