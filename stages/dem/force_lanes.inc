// The force loop's lanes, written once for every width: included by force_lanes.hpp with DPIFLOW_LANE_NS =
// w4 (AVX2, four lanes), w8 (AVX-512, eight) or w16 (two AVX-512 registers, sixteen), DPIFLOW_LANE_FN the
// inline helpers' attribute and DPIFLOW_LANE_TARGET the members' (lane_ops.hpp, lane_ops8.hpp,
// lane_ops16.hpp). Inside, W is the width, V a register (or pair), M a lane mask. Not a header of its own: no
// include guard, no includes. NOLINTBEGIN

namespace lanes::DPIFLOW_LANE_NS {

// W contact histories (contact_state.hpp: xi, s at the start, then s_prev, s_prev2, jkr_sf, live) into the
// lanes, and back: lanes outside `keep` and lanes the kernel left alone store what they held.
template <bool Jkr>
DPIFLOW_LANE_FN void load_history(ContactHistory* const* h, LaneContact& c, V& w4) {
  const double* r[W];
  for (int k = 0; k < W; ++k) r[k] = h[k]->xi.data();
  rows(r, c.xi0, c.xi1, c.xi2, c.s);
  if constexpr (Jkr) {
    for (int k = 0; k < W; ++k) r[k] = &h[k]->s_prev;
    rows(r, c.s_prev, c.s_prev2, c.jkr_sf, w4);
  }
}
template <unsigned F>
DPIFLOW_LANE_FN void store_history(ContactHistory* const* h, M keep, const LaneContact& c,
                                   const LaneResult& r, V w4) {
  constexpr bool kM = (F & kMindlin) != 0, kJ = (F & kJkr) != 0;
  const V x0 = kM ? pick(keep, r.xi0, c.xi0) : c.xi0, x1 = kM ? pick(keep, r.xi1, c.xi1) : c.xi1,
          x2 = kM ? pick(keep, r.xi2, c.xi2) : c.xi2, s = kJ ? pick(keep, r.s, c.s) : c.s;
  double* p[W];
  for (int k = 0; k < W; ++k) p[k] = h[k]->xi.data();
  store_rows(p, x0, x1, x2, s);
  if constexpr (kJ) {
    for (int k = 0; k < W; ++k) p[k] = &h[k]->s_prev;
    store_rows(p, pick(keep, r.s_prev, c.s_prev), pick(keep, r.s_prev2, c.s_prev2),
               pick(keep, r.jkr_sf, c.jkr_sf), w4);
  }
}

// The running maxima of the guard and the adaptive step over the lanes, as the scalar loop's turns would
// leave them. approach: the candidates (< 0 = none, as lane_kernel gives them), exact in any order since
// every candidate is a square (>= +0) or none, and NaN is none (std::max(a, NaN) = a); the overlap maximum
// lane by lane, but only when a lane exceeds it.
DPIFLOW_LANE_FN void lane_maxima(const LaneResult& r, int touching, int active, double rmin, const int* ii,
                                 const int* jj, const LoopConstants& lc, OverlapMax& om) {
  if (lc.watch_approach) {
    const V cand = pick(both(mask(active), ord(r.approach, r.approach)), r.approach, set1(-1.0));
    const double m = max_of(cand);
    if (m >= 0) om.approach2 = std::max(om.approach2, m);
  }
  if (bits(gt(r.delta, set1(om.ratio * rmin))) & touching) {
    alignas(64) double delta[W];
    store(delta, r.delta);
    for (int k = 0; k < W; ++k)
      if ((touching & (1 << k)) && delta[k] > om.ratio * rmin) {
        om.ratio = delta[k] / rmin;
        om.i = ii[k];
        om.j = jj[k];
      }
  }
}

// The packed 3-vectors at base + 3 idx[k], one register per component: four doubles at each address (the
// fourth, the next particle's, unused) where by_rows, else gathered (idx3 = 3 idx)
template <class I>
DPIFLOW_LANE_FN void fetch3(bool by_rows, const double* base, const int* idx, I idx3, V& a0, V& a1, V& a2) {
  if (by_rows) {
    const double* r[W];
    for (int l = 0; l < W; ++l) r[l] = base + 3 * static_cast<std::size_t>(idx[l]);
    V unused;
    rows(r, a0, a1, a2, unused);
  } else {
    gather3(base, idx3, a0, a1, a2);
  }
}

}  // namespace lanes::DPIFLOW_LANE_NS

// The drugs idx[0 .. W-1] against the large body of `cv`, as W turns of the scalar carrier loop would do
// them: drugs in its range, in increasing order, none of the scalar loop's skips (force_loop.hpp, the
// carrier's range pass, lists them). Returns false, having changed nothing (the memo is a cache, not state),
// when they have to go through the scalar loop: drugs of another kind (another memo key) than the first,
// JKR without adhesion, or a history to release.
template <unsigned F>
DPIFLOW_LANE_TARGET bool System::carrier_lanes(const int* idx, const CarrierView& cv, PairMemo& memo,
                                               const LoopConstants& lc, OverlapMax& om,
                                               std::integral_constant<int, lanes::DPIFLOW_LANE_NS::W>) {
  using namespace lanes::DPIFLOW_LANE_NS;
  static_assert((F & (kHertz | kJkr)) != 0 && (F & kLog) == 0, "the lanes cover Hertz and JKR, no log");
  constexpr bool kHistory = (F & (kMindlin | kJkr)) != 0;
  constexpr bool kJ = (F & kJkr) != 0;
  auto& P = particles;
  // the memo's key: the first drug's, and every other drug's the same
  const auto i0 = static_cast<std::size_t>(idx[0]);
  const int mat0 = P.material[i0];
  for (int k = 1; k < W; ++k)
    if (P.material[static_cast<std::size_t>(idx[k])] != mat0) return false;
  const PairParams* p = &materials.pair(mat0, cv.material);
  const double ri = P.radius[i0], inv_m = P.inv_mass[i0] + cv.inv_m, mi = P.mass[i0];
  if (!memo.holds(p, ri, cv.r, inv_m, mi)) refresh_memo<F, false>(memo, p, ri, cv.r, inv_m, mi, lc.h_min);
  const auto vi = load_index(idx);
  const M same =
      both(both(eq(gather(P.radius.data(), vi), set1(ri)), eq(gather(P.mass.data(), vi), set1(mi))),
           eq(add(gather(P.inv_mass.data(), vi), set1(cv.inv_m)), set1(inv_m)));
  if (bits(same) != kAll) return false;
  if (kJ && !(p->work > 0)) return false;  // JKR without adhesion: the scalar loop's Hertz branch
  const auto vi3 = times3(vi);
  // the drugs' 3-vectors: four doubles at each (the fourth is the next particle's, unused), unless one of
  // them is the last particle, whose fourth would lie past the array: then gathered
  int last = 0;
  for (int k = 0; k < W; ++k) last = std::max(last, idx[k]);
  const bool by_rows = static_cast<std::size_t>(last) + 1 < P.size();
  LaneContact c;
  c.use = all_ones();
  c.inv_m = set1(memo.inv_m);
  c.damping = set1(memo.damping);
  c.mindlin = set1(memo.mindlin);
  V x0, x1, x2;
  fetch3(by_rows, P.x[0].data(), idx, vi3, x0, x1, x2);
  const V d0 = sub(x0, set1(cv.x[0])), d1 = sub(x1, set1(cv.x[1])), d2 = sub(x2, set1(cv.x[2]));
  const V dist = sqrt(dot(d0, d1, d2, d0, d1, d2));
  const V inv = div(set1(1.0), dist);
  c.n0 = mul(d0, inv);
  c.n1 = mul(d1, inv);
  c.n2 = mul(d2, inv);
  const double sum_r = ri + cv.r;
  c.gap = sub(dist, set1(sum_r));
  fetch3(by_rows, P.v[0].data(), idx, vi3, c.vi0, c.vi1, c.vi2);
  fetch3(by_rows, P.w[0].data(), idx, vi3, c.wi0, c.wi1, c.wi2);
  c.vj0 = set1(cv.v[0]);
  c.vj1 = set1(cv.v[1]);
  c.vj2 = set1(cv.v[2]);
  c.wj0 = set1(cv.w[0]);
  c.wj1 = set1(cv.w[1]);
  c.wj2 = set1(cv.w[2]);
  if constexpr ((F & kRolling) != 0) c.iis = add(gather(P.inv_inertia.data(), vi), set1(cv.inv_i));
  ContactHistory* h[W];
  for (int k = 0; k < W; ++k) h[k] = cv.hist + idx[k];
  [[maybe_unused]] V w4;  // the word after jkr_sf (live), stored back as it was
  if constexpr (kHistory) load_history<kJ>(h, c, w4);
  LaneResult r;
  lane_kernel<F>(c, memo, *p, lc, r);
  const int touching = bits(r.touch);
  if constexpr (kHistory)
    if (touching != kAll)
      for (int k = 0; k < W; ++k)
        if (!(touching & (1 << k)) && h[k]->live) return false;  // to release
  // the histories (those of lanes not touching come back as they were), the contacts' flags
  if constexpr (kHistory) store_history<F>(h, all_ones(), c, r, w4);
  for (int k = 0; k < W; ++k)
    if (touching & (1 << k)) h[k]->live = true;
  // the drugs' forces and torques (each drug in one lane), then the large body's share, lane by lane in the
  // scalar order
  alignas(64) double f[3][W], t[3][W];
  spill3(f, r.f0, r.f1, r.f2);
  spill3(t, r.ti0, r.ti1, r.ti2);
  constexpr bool kTorque = (F & (kMindlin | kRolling)) != 0;
  for (int k = 0; k < W; ++k) {
    double* fi = P.f[static_cast<std::size_t>(idx[k])].data();
    fi[0] += f[0][k];
    fi[1] += f[1][k];
    fi[2] += f[2][k];
    if constexpr (kTorque) {
      double* ti = P.t[static_cast<std::size_t>(idx[k])].data();
      ti[0] += t[0][k];
      ti[1] += t[1][k];
      ti[2] += t[2][k];
    }
  }
  double* fl = P.f[cv.index].data();
  fl[0] = minus_in_order(fl[0], r.f0);
  fl[1] = minus_in_order(fl[1], r.f1);
  fl[2] = minus_in_order(fl[2], r.f2);
  if constexpr (kTorque) {
    double* tl = P.t[cv.index].data();
    tl[0] = plus_in_order(tl[0], r.tj0);
    tl[1] = plus_in_order(tl[1], r.tj1);
    tl[2] = plus_in_order(tl[2], r.tj2);
  }
  int jdx[W];
  for (int k = 0; k < W; ++k) jdx[k] = static_cast<int>(cv.index);
  lane_maxima(r, touching, kAll, std::min(memo.ri, cv.r), idx, jdx, lc, om);
  if (cv.pinch) {
    alignas(64) double dist_[W];
    store(dist_, dist);
    for (int k = 0; k < W; ++k) {
      const auto i = static_cast<std::size_t>(idx[k]);
      if (backed_[i] && !P.fixed[i] && sum_r - dist_[k] > options.pinch_overlap * ri)
        to_embed_.push_back(static_cast<int>(i));
    }
  }
  ++stats_.lane_batches;
  if constexpr (W >= 8) ++stats_.wide_lane_batches;
  if constexpr (W == 16) ++stats_.paired_lane_batches;
  return true;
}

// The in-range listed pairs near[0 .. W-1] (indices into the list's pi, pj, hist), as W turns of the scalar
// pair loop would do them, or the first `taken` of them, up to the first pair of another kind (another memo
// key, e.g. a drug against one embedded in the wall): returns how many it did. 0 = none, having changed
// nothing: then the scalar loop takes the next `scalar_next` of them (1 when the first pair is of a kind
// alone, W when the batch has a history to release or JKR without adhesion).
template <unsigned F>
DPIFLOW_LANE_TARGET int System::pair_lanes(const int* near, PairMemo& memo, PairMemo& memo_b,
                                           const LoopConstants& lc, OverlapMax& om, bool any_embedded,
                                           int& scalar_next,
                                           std::integral_constant<int, lanes::DPIFLOW_LANE_NS::W>) {
  using namespace lanes::DPIFLOW_LANE_NS;
  static_assert((F & (kHertz | kJkr)) != 0 && (F & kLog) == 0, "the lanes cover Hertz and JKR, no log");
  constexpr bool kHistory = (F & (kMindlin | kJkr)) != 0;
  constexpr bool kJ = (F & kJkr) != 0;
  auto& P = particles;
  const int* pi = list_.pi.data();
  const int* pj = list_.pj.data();
  ContactHistory* hist = list_.hist.data();
  alignas(64) int ii[W], jj[W];
  const auto vk = load_index(near);
  const auto vi = gather_int(pi, vk), vj = gather_int(pj, vk);
  store_index(ii, vi);
  store_index(jj, vj);
  // the memo's key (the scalar loop's memo.holds: the same material pair, both radii, 1/m_i + 1/m_j and
  // m_i): the first pair's, then up to the first pair of another, where pairs of the same materials and
  // radii may have one other mass key (a drug against one embedded in the wall: inv_mass 0), whose
  // constants memo_b caches
  const auto i0 = static_cast<std::size_t>(ii[0]), j0 = static_cast<std::size_t>(jj[0]);
  const PairParams* p = &materials.pair(P.material[i0], P.material[j0]);
  const double ri0 = P.radius[i0], rj0 = P.radius[j0], inv_m0 = P.inv_mass[i0] + P.inv_mass[j0],
               mi0 = P.mass[i0];
  if (!memo.holds(p, ri0, rj0, inv_m0, mi0)) refresh_memo<F, false>(memo, p, ri0, rj0, inv_m0, mi0, lc.h_min);
  const M same_size =
      both(eq(gather(P.radius.data(), vi), set1(ri0)), eq(gather(P.radius.data(), vj), set1(rj0)));
  const V inv_m = add(gather(P.inv_mass.data(), vi), gather(P.inv_mass.data(), vj));
  const V mi = gather(P.mass.data(), vi);
  const int same_material = eq_int(gather_int(P.material.data(), vi), set1_int(P.material[i0])) &
                            eq_int(gather_int(P.material.data(), vj), set1_int(P.material[j0]));
  const int kind = (bits(same_size) & same_material) | 1;  // the first: the memo's own
  const int key_a = (bits(both(eq(inv_m, set1(inv_m0)), eq(mi, set1(mi0)))) & kind) | 1;
  int key_b = 0;
  if (key_a != kAll) {
    const int l = __builtin_ctz(static_cast<unsigned>(~key_a));  // the first pair not of the memo's key
    if (l < W && (kind & (1 << l))) {
      const auto il = static_cast<std::size_t>(ii[l]), jl = static_cast<std::size_t>(jj[l]);
      const double inv_mb = P.inv_mass[il] + P.inv_mass[jl], mib = P.mass[il];
      if (!memo_b.holds(p, ri0, rj0, inv_mb, mib))
        refresh_memo<F, false>(memo_b, p, ri0, rj0, inv_mb, mib, lc.h_min);
      key_b = bits(both(eq(inv_m, set1(inv_mb)), eq(mi, set1(mib)))) & kind;
    }
  }
  const int same = key_a | key_b;
  const int taken = same == kAll ? W : __builtin_ctz(static_cast<unsigned>(~same));
  scalar_next = W;
  if (taken == 1) scalar_next = 1;
  if (taken == 1 || (kJ && !(p->work > 0))) return 0;  // JKR without adhesion: the scalar's Hertz branch
  ContactHistory* h[W];
  for (int l = 0; l < W; ++l) h[l] = hist + near[l];
  const int act = taken == W ? kAll : (1 << taken) - 1;
  const auto vi3 = times3(vi), vj3 = times3(vj);
  const double* x = P.x[0].data();
  LaneContact c;
  c.use = mask(act);
  {
    const M b = mask(key_b);
    c.inv_m = pick(b, set1(memo_b.inv_m), set1(memo.inv_m));
    c.damping = pick(b, set1(memo_b.damping), set1(memo.damping));
    c.mindlin = pick(b, set1(memo_b.mindlin), set1(memo.mindlin));
  }
  V xi0, xi1, xi2, xj0, xj1, xj2;
  // the particles' 3-vectors: four doubles at each (the fourth is the next particle's, unused), unless
  // one of them is the last particle, whose fourth would lie past the array: then gathered
  const auto vlast = set1_int(static_cast<int>(P.size()) - 1);
  const bool by_rows = (eq_int(vi, vlast) | eq_int(vj, vlast)) == 0;
  fetch3(by_rows, x, ii, vi3, xi0, xi1, xi2);
  fetch3(by_rows, x, jj, vj3, xj0, xj1, xj2);
  const V d0 = sub(xi0, xj0), d1 = sub(xi1, xj1), d2 = sub(xi2, xj2);
  const double sr = memo.ri + memo.rj;
  const V dist = sqrt(dot(d0, d1, d2, d0, d1, d2));
  const V inv = div(set1(1.0), dist);
  c.n0 = mul(d0, inv);
  c.n1 = mul(d1, inv);
  c.n2 = mul(d2, inv);
  c.gap = sub(dist, set1(sr));
  fetch3(by_rows, P.v[0].data(), ii, vi3, c.vi0, c.vi1, c.vi2);
  fetch3(by_rows, P.w[0].data(), ii, vi3, c.wi0, c.wi1, c.wi2);
  fetch3(by_rows, P.v[0].data(), jj, vj3, c.vj0, c.vj1, c.vj2);
  fetch3(by_rows, P.w[0].data(), jj, vj3, c.wj0, c.wj1, c.wj2);
  if constexpr ((F & kRolling) != 0)
    c.iis = add(gather(P.inv_inertia.data(), vi), gather(P.inv_inertia.data(), vj));
  [[maybe_unused]] V w4;
  if constexpr (kHistory) load_history<kJ>(h, c, w4);
  LaneResult r;
  lane_kernel<F>(c, memo, *p, lc, r);
  const int touching = bits(r.touch) & act;
  if constexpr (kHistory)
    if (touching != act)
      for (int l = 0; l < taken; ++l)
        if (!(touching & (1 << l)) && h[l]->live) return 0;  // to release
  // lanes past `taken` store their histories back as they were
  if constexpr (kHistory) store_history<F>(h, mask(act), c, r, w4);
  for (int l = 0; l < taken; ++l)
    if (touching & (1 << l)) h[l]->live = true;
  if (any_embedded) {
    alignas(64) double dist_[W];
    store(dist_, dist);
    for (int l = 0; l < taken; ++l) {
      const auto i = static_cast<std::size_t>(ii[l]), j = static_cast<std::size_t>(jj[l]);
      if (dist_[l] < sr) {
        if (embedded_[i]) backed_[j] = 1;
        if (embedded_[j]) backed_[i] = 1;
      }
    }
  }
  lane_maxima(r, touching, act, std::min(memo.ri, memo.rj), ii, jj, lc, om);
  // the forces and torques, pair by pair in the scalar order (a particle may be in more than one lane)
  alignas(64) double f[3][W], ti[3][W], tj[3][W];
  spill3(f, r.f0, r.f1, r.f2);
  spill3(ti, r.ti0, r.ti1, r.ti2);
  spill3(tj, r.tj0, r.tj1, r.tj2);
  for (int l = 0; l < taken; ++l) {
    double* fi = P.f[static_cast<std::size_t>(ii[l])].data();
    double* fj = P.f[static_cast<std::size_t>(jj[l])].data();
    fi[0] += f[0][l];
    fi[1] += f[1][l];
    fi[2] += f[2][l];
    fj[0] -= f[0][l];
    fj[1] -= f[1][l];
    fj[2] -= f[2][l];
    if constexpr ((F & (kMindlin | kRolling)) != 0) {
      double* tpi = P.t[static_cast<std::size_t>(ii[l])].data();
      double* tpj = P.t[static_cast<std::size_t>(jj[l])].data();
      tpi[0] += ti[0][l];
      tpi[1] += ti[1][l];
      tpi[2] += ti[2][l];
      tpj[0] += tj[0][l];
      tpj[1] += tj[1][l];
      tpj[2] += tj[2][l];
    }
  }
  ++stats_.lane_batches;
  if constexpr (W >= 8) ++stats_.wide_lane_batches;
  if constexpr (W == 16) ++stats_.paired_lane_batches;
  return taken;
}

// NOLINTEND
