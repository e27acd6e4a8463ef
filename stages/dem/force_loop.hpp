// The force loop, a template over the active pair effects (effects/flags.hpp). Included by system.cpp only.
// `if constexpr` removes every effect the scene does not name from the compiled loop.
#pragma once
#include <algorithm>
#include <cmath>

#include "stages/dem/effects/damping.hpp"
#include "stages/dem/effects/hertz.hpp"
#include "stages/dem/effects/jkr.hpp"
#include "stages/dem/effects/mindlin.hpp"
#include "stages/dem/effects/rolling.hpp"
#include "stages/dem/effects/vdw.hpp"
#include "stages/dem/system.hpp"

namespace dpiflow::dem {

// One pair (Wall = false) or sphere-wall contact (Wall = true: 1/R_j = 1/m_j = 0). n points from j to i.
template <unsigned F, bool Wall>
inline void System::interact(int i, int j, const Vec3& n, double gap, double rj, const Vec3& vj,
                             const Vec3& wj, double inv_mj, double inv_ij, int mat_j, ContactHistory& h) {
  auto& P = particles;
  const auto ui = static_cast<std::size_t>(i);
  const double ri = P.radius[ui];
  ContactState c;
  c.p = &materials.pair(P.material[ui], mat_j);
  c.n = n;
  c.delta = -gap;
  if constexpr (Wall)
    c.r_star = ri;
  else
    c.r_star = ri * rj / (ri + rj);
  const double inv_m = P.inv_mass[ui] + inv_mj;
  c.m_star = inv_m > 0 ? 1.0 / inv_m : P.mass[ui];
  if constexpr ((F & kHertz) != 0) effects::hertz(c);
  if constexpr ((F & kJkr) != 0) effects::jkr(c, h);
  if constexpr ((F & (kHertz | kJkr)) != 0) {
    if (c.touching) {
      const Vec3 vrel = P.v[ui] - vj - (ri * P.w[ui] + rj * wj).cross(n);
      const double vn = vrel.dot(n);
      if constexpr ((F & kDamping) != 0) effects::damping(c, vn);
      if constexpr ((F & kMindlin) != 0) effects::mindlin(c, h, vrel - vn * n, dt_);
      if constexpr ((F & kRolling) != 0) effects::rolling(c, P.w[ui] - wj, P.inv_inertia[ui] + inv_ij, dt_);
      const double ratio = c.delta / (Wall ? ri : std::min(ri, rj));
      if (ratio > max_overlap_ratio_) {
        max_overlap_ratio_ = ratio;
        overlap_i_ = i;
        overlap_j_ = j;
      }
      if constexpr ((F & kLog) != 0) {
        if (h.t_start < 0) h.t_start = time_;
        h.peak_overlap = std::max(h.peak_overlap, c.delta);
        h.peak_force = std::max(h.peak_force, std::abs(c.fn));
      }
    } else {
      if constexpr ((F & (kMindlin | kLog)) != 0) release(h, i, j);
    }
  }
  if constexpr ((F & kVdw) != 0) {
    if (gap <= options.h_cut && c.p->hamaker > 0) {
      const double h_eff = std::max(gap, options.h_min);
      if constexpr (Wall)
        c.fn -= effects::vdw_sphere_plane(c.p->hamaker, ri, h_eff);
      else
        c.fn -= effects::vdw_sphere_sphere(c.p->hamaker, ri, rj, h_eff);
    }
  }
  const Vec3 force = c.fn * n + c.ft;
  P.f[ui] += force;
  if constexpr ((F & (kMindlin | kRolling)) != 0) {
    const Vec3 tq = -(n.cross(c.ft));
    P.t[ui] += ri * tq + c.mr;
    if constexpr (!Wall) {
      const auto uj = static_cast<std::size_t>(j);
      P.t[uj] += rj * tq - c.mr;
    }
  }
  if constexpr (!Wall) P.f[static_cast<std::size_t>(j)] -= force;
}

template <unsigned F>
void System::compute_forces() {
  auto& P = particles;
  const std::size_t np = P.size();
  for (std::size_t i = 0; i < np; ++i) {
    P.f[i].setZero();
    P.t[i].setZero();
  }
  constexpr bool kHistory = (F & (kMindlin | kJkr | kLog)) != 0;
  const double range = range_;
  const bool pinch = pinch_on_;
  const bool any_embedded = n_embedded_ > 0;
  // small-small pairs from the Verlet list
  {
    const std::size_t npairs = list_.pi.size();
    const int* pi = list_.pi.data();
    const int* pj = list_.pj.data();
    ContactHistory* hist = list_.hist.data();
    for (std::size_t k = 0; k < npairs; ++k) {
      const auto i = static_cast<std::size_t>(pi[k]), j = static_cast<std::size_t>(pj[k]);
      const Vec3 d = P.x[i] - P.x[j];
      const double sum_r = P.radius[i] + P.radius[j];
      const double lim = sum_r + range;
      const double d2 = d.squaredNorm();
      if (d2 > lim * lim) {
        if constexpr (kHistory) release(hist[k], pi[k], pj[k]);
        continue;
      }
      const double dist = std::sqrt(d2);
      if (any_embedded && dist < sum_r) {
        if (embedded_[i]) backed_[j] = 1;
        if (embedded_[j]) backed_[i] = 1;
      }
      interact<F, false>(pi[k], pj[k], d / dist, dist - sum_r, P.radius[j], P.v[j], P.w[j], P.inv_mass[j],
                         P.inv_inertia[j], P.material[j], hist[k]);
    }
  }
  // large bodies against everything else, directly
  for (std::size_t l = 0; l < large_.size(); ++l) {
    const auto L = static_cast<std::size_t>(large_[l]);
    auto& lh = large_hist_[l];
    for (std::size_t i = 0; i < np; ++i) {
      if (i == L) continue;
      if (P.fixed[i] && P.fixed[L]) continue;
      // a pair of two large bodies is visited once, from the one listed first
      bool other_large_first = false;
      for (std::size_t q = 0; q < l; ++q)
        if (static_cast<std::size_t>(large_[q]) == i) other_large_first = true;
      if (other_large_first) continue;
      if (embedded_[i]) continue;  // pressed into the wall: the large body passes over it
      const Vec3 d = P.x[i] - P.x[L];
      const double sum_r = P.radius[i] + P.radius[L];
      const double lim = sum_r + range;
      const double d2 = d.squaredNorm();
      if (d2 > lim * lim) {
        if constexpr (kHistory) release(lh[i], static_cast<int>(i), static_cast<int>(L));
        continue;
      }
      const double dist = std::sqrt(d2);
      interact<F, false>(static_cast<int>(i), static_cast<int>(L), d / dist, dist - sum_r, P.radius[L],
                         P.v[L], P.w[L], P.inv_mass[L], P.inv_inertia[L], P.material[L], lh[i]);
      if (pinch && backed_[i] && !P.fixed[i] && sum_r - dist > options.pinch_overlap * P.radius[i])
        to_embed_.push_back(static_cast<int>(i));
    }
  }
  // walls
  if (pinch) std::fill(backed_.begin(), backed_.end(), std::uint8_t{0});
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const WallSurface& s = *walls_[w].surface;
    const int wm = walls_[w].material;
    auto& wh = wall_hist_[w];
    WallContact wc;
    for (std::size_t i = 0; i < np; ++i) {
      if (P.fixed[i]) continue;
      if (!s.nearest(P.x[i], P.radius[i], range, time_, wc)) {
        if constexpr (kHistory) release(wh[i], static_cast<int>(i), -1 - static_cast<int>(w));
        continue;
      }
      if (wc.gap < -P.radius[i]) {
        through_wall_ = static_cast<int>(i);
        through_wall_id_ = static_cast<int>(w);
      }
      if (pinch && wc.gap < 0) backed_[i] = 1;
      interact<F, true>(static_cast<int>(i), -1 - static_cast<int>(w), wc.normal, wc.gap, 0.0,
                        wc.wall_velocity, Vec3::Zero(), 0.0, 0.0, wm, wh[i]);
    }
  }
  for (auto& b : body_) b->apply(P, time_);
  if (!to_embed_.empty()) {
    for (int i : to_embed_) embed(static_cast<std::size_t>(i));
    to_embed_.clear();
  }
}

}  // namespace dpiflow::dem
