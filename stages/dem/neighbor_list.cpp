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
    while (tsize < 2 * n) tsize <<= 1;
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
    // the members bucket by bucket, as packed records (x, y, z, radius + range + skin, particle id); within a
    // bucket in the members' order, i.e. by ascending id (members are ascending)
    sorted_.resize(n);
    {
      fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
      const double extra = range_ + skin_;
      for (std::size_t k = 0; k < n; ++k) {
        const auto q = static_cast<std::size_t>(fill_[static_cast<std::size_t>(bucket_of_[k])]++);
        sorted_[q] = {xr[3 * k], xr[3 * k + 1], xr[3 * k + 2], rad[members[k]] + extra, members[k]};
      }
    }
    std::array<std::size_t, 27> buckets{};
    // each bucket once per particle (two neighbour cells may hash to one bucket): stamp_[b] = last k that
    // took it
    stamp_.assign(tsize, -1);
    const int* start = cell_start_.data();
    const Slot* slot = sorted_.data();
    std::size_t o = 0;  // the old list, sorted by (i, j) like the new one: its histories are carried over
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
      const int i = members[k];
      const double xi0 = xr[3 * k], xi1 = xr[3 * k + 1], xi2 = xr[3 * k + 2];
      const double ri = rad[i];
      found_.clear();
      for (std::size_t b = 0; b < nb; ++b) {
        // ids ascend within a bucket: walk down from its end while they exceed i
        for (int q = start[buckets[b] + 1] - 1; q >= start[buckets[b]] && slot[q].id > i; --q) {
          const Slot& c = slot[q];
          const double d0 = c.x - xi0, d1 = c.y - xi1, d2 = c.z - xi2;
          const double cut = ri + c.r_extra;
          if (d0 * d0 + d1 * d1 + d2 * d2 < cut * cut) found_.push_back(c.id);
        }
      }
      std::sort(found_.begin(), found_.end());
      for (int j : found_) {
        npi_.push_back(i);
        npj_.push_back(j);
        while (o < pi.size() && (pi[o] < i || (pi[o] == i && pj[o] < j))) ++o;
        const bool carry = o < pi.size() && pi[o] == i && pj[o] == j && history_active(hist[o]);
        nhist_.push_back(carry ? hist[o] : ContactHistory{});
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
}

}  // namespace dpiflow::dem
