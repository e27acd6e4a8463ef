// The force loop, a template over the active pair effects (effects/flags.hpp). Included by system.cpp only.
// `if constexpr` removes every effect the scene does not name from the compiled loop.
// Written on plain double components (particles.hpp: a std::vector<Vec3> is 3 doubles per particle, packed):
// at -O2 GCC leaves many small Eigen expressions as out-of-line calls, which cost more than the arithmetic.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "stages/dem/effects/damping.hpp"
#include "stages/dem/effects/hertz.hpp"
#include "stages/dem/effects/jkr.hpp"
#include "stages/dem/effects/mindlin.hpp"
#include "stages/dem/effects/rolling.hpp"
#include "stages/dem/effects/vdw.hpp"
#include "stages/dem/force_lanes.hpp"
#include "stages/dem/geometry/plane_wall.hpp"
#include "stages/dem/pair_memo.hpp"
#include "stages/dem/range_lanes.hpp"
#include "stages/dem/system.hpp"

namespace dpiflow::dem {

// One pair (Wall = false) or sphere-wall contact (Wall = true: 1/R_j = 1/m_j = 0). n points from j to i.
template <unsigned F, bool Wall>
[[gnu::always_inline]] inline void System::interact(int i, int j, const double* n, double gap, double rj,
                                                    const double* vj, const double* wj, double inv_mj,
                                                    double inv_ij, int mat_j, ContactHistory& h,
                                                    [[maybe_unused]] ContactLogState* lg, PairMemo& memo,
                                                    [[maybe_unused]] const LoopConstants& lc,
                                                    [[maybe_unused]] OverlapMax& om) {
  auto& P = particles;
  const auto ui = static_cast<std::size_t>(i);
  const double ri = P.radius[ui];
  ContactState c;
  c.p = &materials.pair(P.material[ui], mat_j);
  c.n = Vec3(n[0], n[1], n[2]);
  c.delta = -gap;
  const double inv_m = P.inv_mass[ui] + inv_mj;
  const double mi = P.mass[ui];
  if (!memo.holds(c.p, ri, rj, inv_m, mi)) refresh_memo<F, Wall>(memo, c.p, ri, rj, inv_m, mi, lc.h_min);
  c.r_star = memo.r_star;
  c.m_star = memo.m_star;
  if constexpr ((F & kHertz) != 0) effects::hertz(c);
  if constexpr ((F & kJkr) != 0) effects::jkr(c, h);
  double ft[3] = {0, 0, 0};
  double mr[3] = {0, 0, 0};  // rolling torque on i (minus on j)
  if constexpr ((F & (kHertz | kJkr)) != 0) {
    if (c.touching) {
      h.live = true;
      const double* vi = P.v[ui].data();
      const double* wi = P.w[ui].data();
      // relative velocity at the contact point: v_i - v_j - (r_i w_i + r_j w_j) x n
      const double s0 = ri * wi[0] + rj * wj[0], s1 = ri * wi[1] + rj * wj[1], s2 = ri * wi[2] + rj * wj[2];
      const double vr0 = vi[0] - vj[0] - (s1 * n[2] - s2 * n[1]);
      const double vr1 = vi[1] - vj[1] - (s2 * n[0] - s0 * n[2]);
      const double vr2 = vi[2] - vj[2] - (s0 * n[1] - s1 * n[0]);
      const double vn = vr0 * n[0] + vr1 * n[1] + vr2 * n[2];
      if (lc.watch_approach) {
        // adaptive step (system.hpp): the speed this contact's relative normal motion and stored Hertz energy
        // add up to, which an elastic contact keeps throughout: (1/2) m* v^2 = (1/2) m* v_n^2 + U, U = (2/5)
        // |F_cn| delta (v_n: the spin terms have no part along n)
        const double u = 0.8 * c.load * c.delta * inv_m;
        om.approach2 = std::max(om.approach2, vn * vn + ((F & kJkr) != 0 ? std::max(0.0, u) : u));
      }
      if constexpr ((F & kDamping) != 0) effects::damping(c, memo.damping, vn);
      if constexpr ((F & kMindlin) != 0) {
        const double vt[3] = {vr0 - vn * n[0], vr1 - vn * n[1], vr2 - vn * n[2]};
        effects::mindlin_xyz(h.xi.data(), n, vt, c.p->mu_s, c.p->g_star, memo.mindlin, c.a, c.sqrt_a, c.load,
                             lc.dt, ft);
      }
      if constexpr ((F & kRolling) != 0) {
        const double wr[3] = {wi[0] - wj[0], wi[1] - wj[1], wi[2] - wj[2]};
        effects::rolling_xyz(wr, n, c.p->mu_r * c.r_star, c.load, P.inv_inertia[ui] + inv_ij, lc.dt, mr);
      }
      const double rmin = Wall ? ri : std::min(ri, rj);
      if (c.delta > om.ratio * rmin) {  // the guard's largest overlap / smaller radius
        om.ratio = c.delta / rmin;
        om.i = i;
        om.j = j;
      }
      if constexpr ((F & kLog) != 0) {
        if (lg->t_start < 0) lg->t_start = time_;
        lg->peak_overlap = std::max(lg->peak_overlap, c.delta);
        lg->peak_force = std::max(lg->peak_force, std::abs(c.fn));
      }
    } else {
      if (lc.watch_approach) {  // adaptive step: the normal approach speed of a pair apart
        const double* vi = P.v[ui].data();
        const double a = (vj[0] - vi[0]) * n[0] + (vj[1] - vi[1]) * n[1] + (vj[2] - vi[2]) * n[2];
        if (a > 0) om.approach2 = std::max(om.approach2, a * a);
      }
      if constexpr ((F & (kMindlin | kLog | kJkr)) != 0)
        if (h.live) release(h, lg, i, j);
    }
  }
  if constexpr ((F & kVdw) != 0) {
    if (gap <= lc.h_cut && c.p->hamaker > 0) {
      const double h_eff = std::max(gap, lc.h_min);
      if (h_eff == lc.h_min)
        c.fn -= memo.vdw_min;
      else if constexpr (Wall)
        c.fn -= effects::vdw_sphere_plane(c.p->hamaker, ri, h_eff);
      else
        c.fn -= effects::vdw_sphere_sphere(c.p->hamaker, ri, rj, h_eff);
    }
  }
  if constexpr ((F & kMindlin) == 0) {
    ft[0] = c.ft.x();
    ft[1] = c.ft.y();
    ft[2] = c.ft.z();
  }
  const double f0 = c.fn * n[0] + ft[0], f1 = c.fn * n[1] + ft[1], f2 = c.fn * n[2] + ft[2];
  double* fi = P.f[ui].data();
  fi[0] += f0;
  fi[1] += f1;
  fi[2] += f2;
  if constexpr (!Wall) {
    double* fj = P.f[static_cast<std::size_t>(j)].data();
    fj[0] -= f0;
    fj[1] -= f1;
    fj[2] -= f2;
  }
  if constexpr ((F & (kMindlin | kRolling)) != 0) {
    // torque of ft about each centre: -(n x ft) r, plus the rolling torque
    const double q0 = -(n[1] * ft[2] - n[2] * ft[1]);
    const double q1 = -(n[2] * ft[0] - n[0] * ft[2]);
    const double q2 = -(n[0] * ft[1] - n[1] * ft[0]);
    double* ti = P.t[ui].data();
    const double m0 = mr[0], m1 = mr[1], m2 = mr[2];
    ti[0] += ri * q0 + m0;
    ti[1] += ri * q1 + m1;
    ti[2] += ri * q2 + m2;
    if constexpr (!Wall) {
      double* tj = P.t[static_cast<std::size_t>(j)].data();
      tj[0] += rj * q0 - m0;
      tj[1] += rj * q1 - m1;
      tj[2] += rj * q2 - m2;
    }
  }
}

template <unsigned F>
void System::compute_forces() {
  auto& P = particles;
  const std::size_t np = P.size();
  // P.f and P.t are zero on entry: System::step() clears them after their last use, init() before the first
  // call
  constexpr bool kHistory = (F & (kMindlin | kJkr | kLog)) != 0;
  constexpr bool kL = (F & kLog) != 0;  // the log's arrays (list_.log, large_log_, wall_log_) exist
  const double range = range_;
  const bool pinch = pinch_on_;
  const bool any_embedded = n_embedded_ > 0;
  const double* x = P.x.data()->data();
  const double* rad = P.radius.data();
  PairMemo memo;  // reset before each loop below: the wall loop computes other constants from the same key
  const LoopConstants lc{options.h_cut, options.h_min, dt_, adaptive()};
#if DPIFLOW_LANES
  // eight contacts at a time where the CPU has AVX-512, four where it has AVX2 (force_lanes.hpp); a batch
  // of eight the lanes hand back goes through them four at a time, a batch of four through the scalar code
  constexpr bool kLanes = (F & (kHertz | kJkr)) != 0 && (F & kLog) == 0;
#endif
  OverlapMax om{max_overlap_ratio_, overlap_i_, overlap_j_, 0.0};
  // small-small pairs from the Verlet list, in two passes: a lean one over every listed pair that keeps those
  // in range (and releases the histories of those that left it), then the contacts
  {
    const std::size_t npairs = list_.pi.size();
    const int* pi = list_.pi.data();
    const int* pj = list_.pj.data();
    ContactHistory* hist = list_.hist.data();
    const double* cut2 = list_.cut2.data();
    near_.resize(npairs);
    int* near = near_.data();
    std::uint8_t* was_near = list_.was_near.data();
    std::size_t nn = 0, k0 = 0;
#if DPIFLOW_LANES
    if (lanes_ >= 8) {  // eight at a time (range_lanes.hpp), the rest below
      k0 = npairs - npairs % 8;
      gone_.resize(k0);
      std::size_t ng = 0;
      nn = lanes::w8::range_pass(pi, pj, cut2, x, np, k0, near, was_near, gone_.data(), &ng);
      if constexpr (kHistory)
        for (std::size_t g = 0; g < ng; ++g) {
          const auto k = static_cast<std::size_t>(gone_[g]);
          if (hist[k].live) release(hist[k], kL ? &list_.log[k] : nullptr, pi[k], pj[k]);
        }
    }
#endif
    for (std::size_t k = k0; k < npairs; ++k) {
      const auto i = static_cast<std::size_t>(pi[k]), j = static_cast<std::size_t>(pj[k]);
      const double d0 = x[3 * i] - x[3 * j], d1 = x[3 * i + 1] - x[3 * j + 1],
                   d2 = x[3 * i + 2] - x[3 * j + 2];
      const bool in = d0 * d0 + d1 * d1 + d2 * d2 <= cut2[k];
      near[nn] = static_cast<int>(k);
      nn += in ? 1 : 0;
      // a history is live only while its pair is in range (released the first pass it is not): was_near
      // says which can hold one
      if constexpr (kHistory)
        if (!in && was_near[k] && hist[k].live) release(hist[k], kL ? &list_.log[k] : nullptr, pi[k], pj[k]);
      was_near[k] = in ? 1 : 0;
    }
#if DPIFLOW_LANES
    // the lanes' turns: sixteen at a time from `wide_from`, eight from `eight_from`, four from `scalar_until`
    std::size_t scalar_until = 0, eight_from = 0, wide_from = 0;
    PairMemo memo_b;  // the lanes' second mass key (pair_lanes)
#endif
    for (std::size_t q = 0; q < nn; ++q) {
#if DPIFLOW_LANES
      if constexpr (kLanes) {
        // a batch may end early, at a pair of another kind (pair_lanes); the next narrower lanes take what
        // a batch hands back (sixteen: eight at a time; eight: four at a time), and the scalar loop one
        // pair of a kind alone or four with a history to release
        int scalar_next = 0;
        if (lanes_ >= 16 && q >= wide_from && q >= eight_from && q >= scalar_until && q + 16 <= nn) {
          if (const int done = pair_lanes<F>(near + q, memo, memo_b, lc, om, any_embedded, scalar_next,
                                             std::integral_constant<int, 16>{})) {
            q += static_cast<std::size_t>(done) - 1;
            continue;
          }
          if (scalar_next == 1)
            scalar_until = q + 1;
          else
            wide_from = q + 16;
          ++stats_.lane_handbacks;
        }
        if (lanes_ >= 8 && q >= eight_from && q >= scalar_until && q + 8 <= nn) {
          if (const int done = pair_lanes<F>(near + q, memo, memo_b, lc, om, any_embedded, scalar_next,
                                             std::integral_constant<int, 8>{})) {
            q += static_cast<std::size_t>(done) - 1;
            continue;
          }
          if (scalar_next == 1)
            scalar_until = q + 1;
          else
            eight_from = q + 8;
          ++stats_.lane_handbacks;
        }
        if (lanes_ >= 4 && q >= scalar_until && q + 4 <= nn) {
          if (const int done = pair_lanes<F>(near + q, memo, memo_b, lc, om, any_embedded, scalar_next,
                                             std::integral_constant<int, 4>{})) {
            q += static_cast<std::size_t>(done) - 1;
            continue;
          }
          scalar_until = q + static_cast<std::size_t>(scalar_next);
          ++stats_.lane_handbacks;
        }
      }
#endif
      const auto k = static_cast<std::size_t>(near[q]);
      const auto i = static_cast<std::size_t>(pi[k]), j = static_cast<std::size_t>(pj[k]);
      const double d0 = x[3 * i] - x[3 * j], d1 = x[3 * i + 1] - x[3 * j + 1],
                   d2 = x[3 * i + 2] - x[3 * j + 2];
      const double sum_r = rad[i] + rad[j];
      const double dist = root(d0 * d0 + d1 * d1 + d2 * d2);
      if (any_embedded && dist < sum_r) {
        if (embedded_[i]) backed_[j] = 1;
        if (embedded_[j]) backed_[i] = 1;
      }
      const double inv = 1.0 / dist;
      const double n[3] = {d0 * inv, d1 * inv, d2 * inv};
      interact<F, false>(pi[k], pj[k], n, dist - sum_r, rad[j], P.v[j].data(), P.w[j].data(), P.inv_mass[j],
                         P.inv_inertia[j], P.material[j], hist[k], kL ? &list_.log[k] : nullptr, memo, lc,
                         om);
    }
  }
  // large bodies against everything else, directly: with lanes in two passes, as for the listed pairs (a
  // lean one that releases the histories of the particles out of range and lists those in it, in order,
  // without the skips, then the contacts), else in one
  memo = PairMemo{};
  for (std::size_t l = 0; l < large_.size(); ++l) {
    const auto L = static_cast<std::size_t>(large_[l]);
    auto& lh = large_hist_[l];
    ContactLogState* llog = kL ? large_log_[l].data() : nullptr;
    const double xl0 = x[3 * L], xl1 = x[3 * L + 1], xl2 = x[3 * L + 2];
    const double rl = rad[L];
    const bool fixed_l = P.fixed[L] != 0;
    const double* vl = P.v[L].data();
    const double* wl = P.w[L].data();
    const CarrierView cv{L,
                         {xl0, xl1, xl2},
                         rl,
                         vl,
                         wl,
                         P.inv_mass[L],
                         P.inv_inertia[L],
                         P.material[L],
                         fixed_l,
                         pinch,
                         lh.data(),
                         large_.data(),
                         l};
    // the particle i against the large body, from the range test on (dd: its squared centre distance)
    const auto contact = [&](std::size_t i, double d0, double d1, double d2, double dd) {
      const double sum_r = rad[i] + rl;
      const double dist = root(dd);
      const double inv = 1.0 / dist;
      const double n[3] = {d0 * inv, d1 * inv, d2 * inv};
      interact<F, false>(static_cast<int>(i), static_cast<int>(L), n, dist - sum_r, rl, vl, wl, P.inv_mass[L],
                         P.inv_inertia[L], P.material[L], lh[i], kL ? llog + i : nullptr, memo, lc, om);
      if (pinch && backed_[i] && !P.fixed[i] && sum_r - dist > options.pinch_overlap * rad[i])
        to_embed_.push_back(static_cast<int>(i));
    };
    const auto skip = [&](std::size_t i) {
      return i == L || (fixed_l && P.fixed[i]) || cv.large_before(i) || embedded_[i];
    };
#if DPIFLOW_LANES
    if constexpr (kLanes)
      if (lanes_ >= 4) {
        near_.resize(np);
        int* cn = near_.data();
        std::uint8_t* was = large_near_[l].data();
        std::size_t m = 0, i0 = 0;
        if (lanes_ >= 8 && !fixed_l &&
            cv.n_before == 0) {  // eight at a time (range_lanes.hpp), the rest below
          i0 = np - np % 8;
          gone_.resize(i0);
          std::size_t ng = 0;
          m = lanes::w8::carrier_range_pass(x, rad, embedded_.data(), i0, cv.x, rl, range, L, cn, was,
                                            gone_.data(), &ng);
          if constexpr (kHistory)
            for (std::size_t g = 0; g < ng; ++g) {
              const auto i = static_cast<std::size_t>(gone_[g]);
              if (lh[i].live) release(lh[i], nullptr, static_cast<int>(i), static_cast<int>(L));
            }
        }
        for (std::size_t i = i0; i < np; ++i) {
          const double d0 = x[3 * i] - xl0, d1 = x[3 * i + 1] - xl1, d2 = x[3 * i + 2] - xl2;
          const double lim = rad[i] + rl + range;
          const bool in = !(d0 * d0 + d1 * d1 + d2 * d2 > lim * lim);
          if constexpr (kHistory)
            if (!in && was[i] && lh[i].live)
              release(lh[i], nullptr, static_cast<int>(i), static_cast<int>(L));
          was[i] = in ? 1 : 0;
          if (in && !skip(i)) cn[m++] = static_cast<int>(i);
        }
        // sixteen at a time from `wide_from`, eight from `eight_from`, four from `scalar_until`
        std::size_t scalar_until = 0, eight_from = 0, wide_from = 0;
        for (std::size_t q = 0; q < m; ++q) {
          if (lanes_ >= 16 && q >= wide_from && q >= eight_from && q + 16 <= m) {
            if (carrier_lanes<F>(cn + q, cv, memo, lc, om, std::integral_constant<int, 16>{})) {
              q += 15;
              continue;
            }
            wide_from = q + 16;
            ++stats_.lane_handbacks;
          }
          if (lanes_ >= 8 && q >= eight_from && q + 8 <= m) {
            if (carrier_lanes<F>(cn + q, cv, memo, lc, om, std::integral_constant<int, 8>{})) {
              q += 7;
              continue;
            }
            eight_from = q + 8;
            ++stats_.lane_handbacks;
          }
          if (q >= scalar_until && q + 4 <= m) {
            if (carrier_lanes<F>(cn + q, cv, memo, lc, om, std::integral_constant<int, 4>{})) {
              q += 3;
              continue;
            }
            scalar_until = q + 4;
            ++stats_.lane_handbacks;
          }
          const auto i = static_cast<std::size_t>(cn[q]);
          const double d0 = x[3 * i] - xl0, d1 = x[3 * i + 1] - xl1, d2 = x[3 * i + 2] - xl2;
          contact(i, d0, d1, d2, d0 * d0 + d1 * d1 + d2 * d2);
        }
        continue;
      }
#endif
    for (std::size_t i = 0; i < np; ++i) {
      const double d0 = x[3 * i] - xl0, d1 = x[3 * i + 1] - xl1, d2 = x[3 * i + 2] - xl2;
      const double sum_r = rad[i] + rl;
      const double lim = sum_r + range;
      const double dd = d0 * d0 + d1 * d1 + d2 * d2;
      if (dd > lim * lim) {
        if constexpr (kHistory)
          if (lh[i].live) release(lh[i], kL ? llog + i : nullptr, static_cast<int>(i), static_cast<int>(L));
        continue;
      }
      if (skip(i)) continue;
      contact(i, d0, d1, d2, dd);
    }
  }
  // walls (a plane is evaluated inline; other surfaces through WallSurface::nearest)
  if (pinch) std::fill(backed_.begin(), backed_.end(), std::uint8_t{0});
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const WallSurface& s = *walls_[w].surface;
    const int wm = walls_[w].material;
    const int wid = -1 - static_cast<int>(w);
    auto& wh = wall_hist_[w];
    ContactLogState* wlog = kL ? wall_log_[w].data() : nullptr;
    const auto* plane = dynamic_cast<const PlaneWall*>(&s);
    memo = PairMemo{};
    const double zero[3] = {0, 0, 0};
    if (plane) {
      const double pn[3] = {plane->normal().x(), plane->normal().y(), plane->normal().z()};
      const double pp[3] = {plane->point().x(), plane->point().y(), plane->point().z()};
      const auto wall_contact = [&](std::size_t i, double gap) {
        if (gap < -rad[i]) {
          through_wall_ = static_cast<int>(i);
          through_wall_id_ = static_cast<int>(w);
        }
        if (pinch && gap < 0) backed_[i] = 1;
        interact<F, true>(static_cast<int>(i), wid, pn, gap, 0.0, zero, zero, 0.0, 0.0, wm, wh[i],
                          kL ? wlog + i : nullptr, memo, lc, om);
      };
      std::size_t i0 = 0;
#if DPIFLOW_LANES
      if constexpr (kLanes)
        if (lanes_ >= 8) {  // the range test eight at a time (range_lanes.hpp), the rest below
          i0 = np - np % 8;
          near_.resize(np);
          gone_.resize(i0);
          std::size_t ng = 0;
          const std::size_t m =
              lanes::w8::wall_range_pass(x, rad, P.fixed.data(), i0, pp, pn, range, near_.data(),
                                         wall_near_[w].data(), gone_.data(), &ng);
          if constexpr (kHistory)
            for (std::size_t g = 0; g < ng; ++g) {
              const auto i = static_cast<std::size_t>(gone_[g]);
              if (wh[i].live) release(wh[i], nullptr, static_cast<int>(i), wid);
            }
          for (std::size_t q = 0; q < m; ++q) {
            const auto i = static_cast<std::size_t>(near_[q]);
            wall_contact(i, (x[3 * i] - pp[0]) * pn[0] + (x[3 * i + 1] - pp[1]) * pn[1] +
                                (x[3 * i + 2] - pp[2]) * pn[2] - rad[i]);
          }
        }
#endif
      for (std::size_t i = i0; i < np; ++i) {
        const double gap = (x[3 * i] - pp[0]) * pn[0] + (x[3 * i + 1] - pp[1]) * pn[1] +
                           (x[3 * i + 2] - pp[2]) * pn[2] - rad[i];
        if (gap > range || P.fixed[i]) {
          if constexpr (kHistory)
            if (wh[i].live && !P.fixed[i]) release(wh[i], kL ? wlog + i : nullptr, static_cast<int>(i), wid);
          continue;
        }
        wall_contact(i, gap);
      }
      continue;
    }
    WallContact wc;
    for (std::size_t i = 0; i < np; ++i) {
      if (P.fixed[i]) continue;
      if (!s.nearest(P.x[i], P.radius[i], range, time_, wc)) {
        if constexpr (kHistory)
          if (wh[i].live) release(wh[i], kL ? wlog + i : nullptr, static_cast<int>(i), wid);
        continue;
      }
      if (wc.gap < -P.radius[i]) {
        through_wall_ = static_cast<int>(i);
        through_wall_id_ = static_cast<int>(w);
      }
      if (pinch && wc.gap < 0) backed_[i] = 1;
      interact<F, true>(static_cast<int>(i), wid, wc.normal.data(), wc.gap, 0.0, wc.wall_velocity.data(),
                        zero, 0.0, 0.0, wm, wh[i], kL ? wlog + i : nullptr, memo, lc, om);
    }
  }
  max_overlap_ratio_ = om.ratio;
  overlap_i_ = om.i;
  overlap_j_ = om.j;
  approach_ = root(om.approach2);
  for (auto& b : body_) b->apply(P, time_);
  if (!to_embed_.empty()) {
    for (int i : to_embed_) embed(static_cast<std::size_t>(i));
    to_embed_.clear();
  }
}

}  // namespace dpiflow::dem
