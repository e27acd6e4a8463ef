#include "stages/dem/neighbor_list.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include "stages/dem/lane_ops8.hpp"

namespace dpiflow::dem {
namespace {

inline std::size_t hash_cell(long long x, long long y, long long z, std::size_t mask) {
  const auto h = static_cast<unsigned long long>(x) * 73856093ULL ^
                 static_cast<unsigned long long>(y) * 19349663ULL ^
                 static_cast<unsigned long long>(z) * 83492791ULL;
  return static_cast<std::size_t>(h ^ (h >> 29)) & mask;
}

inline bool history_active(const ContactHistory& h) {
  return h.active();
}

// The candidates j > i within d_ij < r_i + r_extra_j of the point (x0, x1, x2): their ids into out, in
// candidate order; returns how many. Without branches on the outcome; eight at a time with AVX-512 (the
// same test, the same bits: (d0 d0 + d1 d1) + d2 d2 < cut^2). out has room for c.n + 8.
std::size_t scan_plain(const NeighborList::Candidates& c, double x0, double x1, double x2, double ri, int i,
                       int* out) {
  std::size_t m = 0;
  for (std::size_t q = 0; q < c.n; ++q) {
    const double d0 = c.x[q] - x0, d1 = c.y[q] - x1, d2 = c.z[q] - x2;
    const double cut = ri + c.r[q];
    out[m] = c.id[q];
    m += static_cast<std::size_t>((c.id[q] > i) & (d0 * d0 + d1 * d1 + d2 * d2 < cut * cut));
  }
  return m;
}

#if defined(__x86_64__) && defined(__GNUC__)
[[gnu::target("avx512f,avx512vl")]] std::size_t scan_wide(const NeighborList::Candidates& c, double x0,
                                                          double x1, double x2, double ri, int i, int* out) {
  const __m512d vx = _mm512_set1_pd(x0), vy = _mm512_set1_pd(x1), vz = _mm512_set1_pd(x2),
                vr = _mm512_set1_pd(ri);
  const __m256i vi = _mm256_set1_epi32(i);
  std::size_t m = 0;
  for (std::size_t q = 0; q < c.n; q += 8) {
    const auto left = c.n - q;
    const __mmask8 t = left >= 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << left) - 1);
    const __m512d d0 = _mm512_sub_pd(_mm512_maskz_loadu_pd(t, c.x + q), vx);
    const __m512d d1 = _mm512_sub_pd(_mm512_maskz_loadu_pd(t, c.y + q), vy);
    const __m512d d2 = _mm512_sub_pd(_mm512_maskz_loadu_pd(t, c.z + q), vz);
    const __m512d cut = _mm512_add_pd(vr, _mm512_maskz_loadu_pd(t, c.r + q));
    const __m512d dd =
        _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(d0, d0), _mm512_mul_pd(d1, d1)), _mm512_mul_pd(d2, d2));
    const __m256i id = _mm256_maskz_loadu_epi32(t, c.id + q);
    const __mmask8 in =
        static_cast<__mmask8>(_mm512_mask_cmp_pd_mask(t, dd, _mm512_mul_pd(cut, cut), _CMP_LT_OQ) &
                              _mm256_cmpgt_epi32_mask(id, vi));
    _mm256_mask_compressstoreu_epi32(out + m, in, id);
    m += static_cast<std::size_t>(__builtin_popcount(in));
  }
  return m;
}
#endif

std::size_t scan_candidates(const NeighborList::Candidates& c, double x0, double x1, double x2, double ri,
                            int i, int* out, bool wide) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (wide) return scan_wide(c, x0, x1, x2, ri, i, out);
#endif
  (void)wide;
  return scan_plain(c, x0, x1, x2, ri, i, out);
}

}  // namespace

#if DPIFLOW_LANES
namespace {
// needs_rebuild's pass over members k = 0 .. n8 - 1 (n8 a multiple of eight), eight at a time: adds the
// displacements d_k to sum (lane by lane, then the lanes in order) and returns the two largest |d_k - m|^2
// in max1 >= max2 (the same values as the scalar pass; the sum's bits may differ, which moves only the
// reference point m of the next check).
[[gnu::target("avx512f,avx512dq,avx512vl,bmi2")]] void displacements_wide(const double* x, const int* mem,
                                                                          const double* xr, std::size_t n8,
                                                                          const double* m, double* sum,
                                                                          double& max1, double& max2) {
  using namespace lanes::w8;
  V s0 = zero(), s1 = zero(), s2 = zero(), top1 = zero(), top2 = zero();
  const V m0 = set1(m[0]), m1 = set1(m[1]), m2 = set1(m[2]);
  const __m256i step = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (std::size_t k = 0; k < n8; k += 8) {
    V x0, x1, x2, r0, r1, r2;
    const __m256i idx = load_index(mem + k);
    if (eq_int(idx, _mm256_add_epi32(set1_int(mem[k]), step)) == 0xFF)  // consecutive particles
      load3(x + 3 * static_cast<std::size_t>(mem[k]), x0, x1, x2);
    else
      gather3(x, times3(idx), x0, x1, x2);
    load3(xr + 3 * k, r0, r1, r2);
    const V d0 = sub(x0, r0), d1 = sub(x1, r1), d2 = sub(x2, r2);
    s0 = add(s0, d0);
    s1 = add(s1, d1);
    s2 = add(s2, d2);
    const V e0 = sub(d0, m0), e1 = sub(d1, m1), e2 = sub(d2, m2);
    const V e = dot(e0, e1, e2, e0, e1, e2);
    // each lane's two largest (a NaN is skipped, as the scalar pass's comparisons skip it)
    top2 = maximum(minimum(e, top1), top2);
    top1 = maximum(e, top1);
  }
  alignas(64) double t[3][8];
  spill3(t, s0, s1, s2);
  for (int c = 0; c < 3; ++c)
    for (int l = 0; l < 8; ++l) sum[c] += t[c][l];
  spill3(t, top1, top2, zero());
  for (int r = 0; r < 2; ++r)
    for (int l = 0; l < 8; ++l) {
      const double e = t[r][l];
      if (e > max2) {
        max2 = e > max1 ? max1 : e;
        max1 = e > max1 ? e : max1;
      }
    }
}
}  // namespace
#endif

bool NeighborList::needs_rebuild(const Particles& p) {
  const std::size_t n = members_.size();
  if (n == 0) return false;
  // Any reference displacement m will do: |d_i - d_j| <= |d_i - m| + |d_j - m|, so no pair that was not
  // listed can have come into range while the two largest |d_i - m| sum to less than the skin. m is the mean
  // displacement of the previous check (one pass instead of two).
  const double m0 = mean_.x(), m1 = mean_.y(), m2 = mean_.z();
  double s0 = 0, s1 = 0, s2 = 0;
  double max1 = 0, max2 = 0;  // the two largest |d_i - m|^2
  const double* xr = x_ref_.data()->data();
  const double* x = p.x.data()->data();
  const int* mem = members_.data();
  std::size_t k0 = 0;
#if DPIFLOW_LANES
  if (wide_) {
    k0 = n - n % 8;
    const double m[3] = {m0, m1, m2};
    double sum[3] = {0, 0, 0};
    displacements_wide(x, mem, xr, k0, m, sum, max1, max2);
    s0 = sum[0];
    s1 = sum[1];
    s2 = sum[2];
  }
#endif
  for (std::size_t k = k0; k < n; ++k) {
    const std::size_t i = 3 * static_cast<std::size_t>(mem[k]);
    const double d0 = x[i] - xr[3 * k], d1 = x[i + 1] - xr[3 * k + 1], d2 = x[i + 2] - xr[3 * k + 2];
    s0 += d0;
    s1 += d1;
    s2 += d2;
    const double e0 = d0 - m0, e1 = d1 - m1, e2 = d2 - m2;
    const double e = e0 * e0 + e1 * e1 + e2 * e2;
    if (e > max2) {
      if (e > max1) {
        max2 = max1;
        max1 = e;
      } else {
        max2 = e;
      }
    }
  }
  const Vec3 sum(s0, s1, s2);
  mean_ = sum / static_cast<double>(n);
  return std::sqrt(max1) + std::sqrt(max2) >= skin_;
}

void NeighborList::build(const Particles& p, const std::vector<int>& members) {
  ++builds_;
  members_ = members;
  mean_ = Vec3::Zero();
  const std::size_t n = members.size();
  x_ref_.resize(n);
  const double* x = p.x.data()->data();
  const double* rad = p.radius.data();
  double* xr = x_ref_.data()->data();
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = 3 * static_cast<std::size_t>(members[k]);
    xr[3 * k] = x[i];
    xr[3 * k + 1] = x[i + 1];
    xr[3 * k + 2] = x[i + 2];
  }
  npi_.clear();
  npj_.clear();
  nhist_.clear();
  nlog_.clear();
  cut2_.clear();
  was_near_.clear();
  const bool carry_log = log_on_ && log.size() == pi.size();
  if (n >= 2) {
    double rmax = 0, lo0 = xr[0], lo1 = xr[1], lo2 = xr[2];
    for (std::size_t k = 0; k < n; ++k) {
      rmax = std::max(rmax, rad[members[k]]);
      lo0 = std::min(lo0, xr[3 * k]);
      lo1 = std::min(lo1, xr[3 * k + 1]);
      lo2 = std::min(lo2, xr[3 * k + 2]);
    }
    const double cs = 2 * rmax + range_ + skin_;
    std::size_t tsize = 1;
    while (tsize < 4 * n) tsize <<= 1;  // few cells share a bucket (each member's cell is visited once)
    const std::size_t mask = tsize - 1;
    cell_start_.assign(tsize + 1, 0);
    bucket_of_.resize(n);
    cx_.resize(n);
    cy_.resize(n);
    cz_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      cx_[k] = static_cast<long long>(std::floor((xr[3 * k] - lo0) / cs));
      cy_[k] = static_cast<long long>(std::floor((xr[3 * k + 1] - lo1) / cs));
      cz_[k] = static_cast<long long>(std::floor((xr[3 * k + 2] - lo2) / cs));
      bucket_of_[k] = static_cast<int>(hash_cell(cx_[k], cy_[k], cz_[k], mask));
      ++cell_start_[static_cast<std::size_t>(bucket_of_[k]) + 1];
    }
    std::partial_sum(cell_start_.begin(), cell_start_.end(), cell_start_.begin());
    // the members bucket by bucket (SoA: x, y, z, radius + range + skin, particle id, member index); within a
    // bucket in the members' order, i.e. by ascending id (members are ascending)
    sx_.resize(n);
    sy_.resize(n);
    sz_.resize(n);
    sr_.resize(n);
    sid_.resize(n);
    sk_.resize(n);
    {
      fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
      const double extra = range_ + skin_;
      for (std::size_t k = 0; k < n; ++k) {
        const auto q = static_cast<std::size_t>(fill_[static_cast<std::size_t>(bucket_of_[k])]++);
        sx_[q] = xr[3 * k];
        sy_[q] = xr[3 * k + 1];
        sz_[q] = xr[3 * k + 2];
        sr_[q] = rad[members[k]] + extra;
        sid_[q] = members[k];
        sk_[q] = static_cast<int>(k);
      }
    }
    // Pass 1, cell by cell: the members of the 27 cells around a cell (each bucket once: two cells may hash
    // to one) copied into one candidate array, then each member of the cell tested against all of them in
    // one loop without branches (scan_candidates); the neighbours j > i of member k go to found_ at
    // seg_begin_[k], in candidate order
    seg_begin_.resize(n);
    seg_len_.resize(n);
    stamp_.assign(tsize, -1);
    const int* start = cell_start_.data();
    std::size_t used = 0;
    long long lx = 0, ly = 0, lz = 0;
    bool have = false;
    std::size_t nc = 0;
    for (std::size_t q = 0; q < n; ++q) {
      const auto k = static_cast<std::size_t>(sk_[q]);
      if (!have || cx_[k] != lx || cy_[k] != ly || cz_[k] != lz) {
        have = true;
        lx = cx_[k];
        ly = cy_[k];
        lz = cz_[k];
        nc = 0;
        const int kk_stamp = static_cast<int>(q);
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz) {
              const std::size_t b = hash_cell(lx + dx, ly + dy, lz + dz, mask);
              if (stamp_[b] == kk_stamp) continue;
              stamp_[b] = kk_stamp;
              const auto b0 = static_cast<std::size_t>(start[b]), b1 = static_cast<std::size_t>(start[b + 1]);
              if (cx_c_.size() < nc + (b1 - b0)) {
                const std::size_t grow = 2 * (nc + (b1 - b0));
                cx_c_.resize(grow);
                cy_c_.resize(grow);
                cz_c_.resize(grow);
                cr_c_.resize(grow);
                cid_c_.resize(grow);
              }
              for (std::size_t e = b0; e < b1; ++e, ++nc) {  // a few each: a loop, not five memmove calls
                cx_c_[nc] = sx_[e];
                cy_c_[nc] = sy_[e];
                cz_c_[nc] = sz_[e];
                cr_c_[nc] = sr_[e];
                cid_c_[nc] = sid_[e];
              }
            }
      }
      if (found_.size() < used + nc + 8) found_.resize(2 * (used + nc + 8));
      const Candidates c{cx_c_.data(), cy_c_.data(), cz_c_.data(), cr_c_.data(), cid_c_.data(), nc};
      const std::size_t m =
          scan_candidates(c, sx_[q], sy_[q], sz_[q], rad[sid_[q]], sid_[q], found_.data() + used, wide_);
      seg_begin_[k] = used;
      seg_len_[k] = m;
      used += m;
    }
    // Pass 2, member by member (ascending id): its neighbours sorted, the pairs listed, the histories of the
    // old list (sorted by (i, j) like the new one) carried over
    std::size_t o = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const int i = members[k];
      const double ri = rad[i];
      int* f = found_.data() + seg_begin_[k];
      const std::size_t m = seg_len_[k];
      for (std::size_t a1 = 1; a1 < m; ++a1) {  // insertion sort: a few to a few tens
        const int v = f[a1];
        std::size_t b1 = a1;
        for (; b1 > 0 && f[b1 - 1] > v; --b1) f[b1] = f[b1 - 1];
        f[b1] = v;
      }
      for (std::size_t e = 0; e < m; ++e) {
        const int j = f[e];
        npi_.push_back(i);
        npj_.push_back(j);
        while (o < pi.size() && (pi[o] < i || (pi[o] == i && pj[o] < j))) ++o;
        const bool carry = o < pi.size() && pi[o] == i && pj[o] == j && history_active(hist[o]);
        nhist_.push_back(carry ? hist[o] : ContactHistory{});
        was_near_.push_back(carry && hist[o].live ? 1 : 0);
        if (log_on_) nlog_.push_back(carry && carry_log ? log[o] : ContactLogState{});
        const double lim = ri + rad[j] + range_;
        cut2_.push_back(lim * lim);
      }
    }
  }
  pi.swap(npi_);
  pj.swap(npj_);
  hist.swap(nhist_);
  log.swap(nlog_);
  cut2.swap(cut2_);
  was_near.swap(was_near_);
}

}  // namespace dpiflow::dem
