#include "stages/dem/neighbor_list.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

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

}  // namespace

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
  for (std::size_t k = 0; k < n; ++k) {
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
  for (std::size_t k = 0; k < n; ++k) x_ref_[k] = p.x[static_cast<std::size_t>(members[k])];
  npi_.clear();
  npj_.clear();
  nhist_.clear();
  if (n >= 2) {
    double rmax = 0;
    Vec3 lo = x_ref_[0];
    for (std::size_t k = 0; k < n; ++k) {
      rmax = std::max(rmax, p.radius[static_cast<std::size_t>(members[k])]);
      lo = lo.cwiseMin(x_ref_[k]);
    }
    const double cs = 2 * rmax + range_ + skin_;
    std::size_t tsize = 1;
    while (tsize < 2 * n) tsize <<= 1;
    const std::size_t mask = tsize - 1;
    cell_start_.assign(tsize + 1, 0);
    bucket_of_.resize(n);
    cx_.resize(n);
    cy_.resize(n);
    cz_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 r = (x_ref_[k] - lo) / cs;
      cx_[k] = static_cast<long long>(std::floor(r.x()));
      cy_[k] = static_cast<long long>(std::floor(r.y()));
      cz_[k] = static_cast<long long>(std::floor(r.z()));
      bucket_of_[k] = static_cast<int>(hash_cell(cx_[k], cy_[k], cz_[k], mask));
      ++cell_start_[static_cast<std::size_t>(bucket_of_[k]) + 1];
    }
    std::partial_sum(cell_start_.begin(), cell_start_.end(), cell_start_.begin());
    cell_items_.resize(n);
    {
      std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
      for (std::size_t k = 0; k < n; ++k)
        cell_items_[static_cast<std::size_t>(fill[static_cast<std::size_t>(bucket_of_[k])]++)] =
            static_cast<int>(k);
    }
    const double extra = range_ + skin_;
    std::array<std::size_t, 27> buckets{};
    std::vector<int> found;
    // each bucket once per particle (two neighbour cells may hash to one bucket): stamp_[b] = last k that
    // took it
    stamp_.assign(tsize, -1);
    for (std::size_t k = 0; k < n; ++k) {
      std::size_t nb = 0;
      const int kk_stamp = static_cast<int>(k);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const std::size_t b = hash_cell(cx_[k] + dx, cy_[k] + dy, cz_[k] + dz, mask);
            if (stamp_[b] == kk_stamp) continue;
            stamp_[b] = kk_stamp;
            buckets[nb++] = b;
          }
      const auto end = buckets.begin() + static_cast<std::ptrdiff_t>(nb);
      const int i = members[k];
      const Vec3& xi = x_ref_[k];
      const double ri = p.radius[static_cast<std::size_t>(i)];
      found.clear();
      for (auto b = buckets.begin(); b != end; ++b) {
        for (int q = cell_start_[*b]; q < cell_start_[*b + 1]; ++q) {
          const auto kk = static_cast<std::size_t>(cell_items_[static_cast<std::size_t>(q)]);
          const int j = members[kk];
          if (j <= i) continue;
          const double cut = ri + p.radius[static_cast<std::size_t>(j)] + extra;
          if ((x_ref_[kk] - xi).squaredNorm() < cut * cut) found.push_back(j);
        }
      }
      std::sort(found.begin(), found.end());
      for (int j : found) {
        npi_.push_back(i);
        npj_.push_back(j);
      }
    }
  }
  // carry the history over: both lists are sorted by (i, j)
  nhist_.assign(npi_.size(), ContactHistory{});
  const bool carry_log = log_on_ && log.size() == pi.size();
  nlog_.assign(log_on_ ? npi_.size() : 0, ContactLogState{});
  std::size_t o = 0;
  for (std::size_t q = 0; q < npi_.size() && o < pi.size(); ++q) {
    while (o < pi.size() && (pi[o] < npi_[q] || (pi[o] == npi_[q] && pj[o] < npj_[q]))) ++o;
    if (o < pi.size() && pi[o] == npi_[q] && pj[o] == npj_[q] && history_active(hist[o])) {
      nhist_[q] = hist[o];
      if (carry_log) nlog_[q] = log[o];
    }
  }
  pi.swap(npi_);
  pj.swap(npj_);
  hist.swap(nhist_);
  log.swap(nlog_);
  cut2.resize(pi.size());
  for (std::size_t k = 0; k < pi.size(); ++k) {
    const auto i = static_cast<std::size_t>(pi[k]), j = static_cast<std::size_t>(pj[k]);
    const double lim = p.radius[i] + p.radius[j] + range_;
    cut2[k] = lim * lim;
  }
}

}  // namespace dpiflow::dem
