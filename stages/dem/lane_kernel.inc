// The contact kernel, written once for every lane width: included by lane_kernel.hpp into namespace
// lanes::w4 (AVX2, four lanes), lanes::w8 (AVX-512, eight) and lanes::w16 (two AVX-512 registers, sixteen),
// where V is the register, M the lane mask and the arithmetic, compares and blends are that width's
// (lane_ops.hpp, lane_ops8.hpp, lane_ops16.hpp); DPIFLOW_LANE_FN is
// that width's target attribute. Not a header of its own: no include guard, no includes.
// NOLINTBEGIN

struct LaneContact {  // W contacts i-j, one per lane; n from j to i
  V n0, n1, n2, gap;
  V vi0, vi1, vi2, wi0, wi1, wi2;
  V vj0, vj1, vj2, wj0, wj1, wj2;
  V iis;                         // 1/I_i + 1/I_j (rolling)
  V xi0, xi1, xi2;               // the tangential springs (Mindlin)
  V s, s_prev, s_prev2, jkr_sf;  // the JKR history (contact_state.hpp, ContactHistory)
  M use;                         // JKR: the lanes to solve (the others may hold anything)
  // the memo's constants that depend on the masses (pair_memo.hpp: 1/m_i + 1/m_j, damping_coefficient and
  // mindlin_damping_coefficient of m*), per lane: a batch may hold pairs of two mass keys
  V inv_m, damping, mindlin;
};

struct LaneResult {
  M touch;                       // lanes in contact (hertz.hpp: unless delta <= 0)
  V delta;                       // overlap
  V f0, f1, f2;                  // force on i (minus on j)
  V ti0, ti1, ti2;               // torque on i: r_i q + m_r
  V tj0, tj1, tj2;               // torque on j: r_j q - m_r
  V xi0, xi1, xi2;               // the springs after the step (lanes not touching: as they were)
  V s, s_prev, s_prev2, jkr_sf;  // JKR: the history after the step (lanes not touching: as it was)
  V approach;  // the adaptive step's candidate for the largest squared approach speed; < 0 = none
};

// jkr.hpp (jkr, jkr_root) on the lanes of c.use with an adhesive pair (p.work > 0): contact forms at delta >=
// 0 and lasts while delta >= delta_f; the root by the same Newton steps from the same start, each lane
// stopping where the scalar solver returns. A lane whose contact breaks (delta < delta_f) comes out not
// touching with its history as it was: the caller hands such a batch back (a live history to release).
DPIFLOW_LANE_FN void jkr_lanes(const LaneContact& c, V delta, double r_star, const PairParams& p,
                               LaneResult& out, M& touch, V& a, V& sqrt_a, V& load, V& fn) {
  const V zero = set1(0.0);
  const double rc = r_star * p.jkr_c;
  const V vrc = set1(rc);
  // s_f is cached per contact; a contact that forms (s <= 0) or has none computes it
  const M fresh = both(c.use, either(le(c.s, zero), le(c.jkr_sf, zero)));
  const V s_f = bits(fresh) ? pick(fresh, set1(std::cbrt(rc * 0.25)), c.jkr_sf) : c.jkr_sf;
  const M apart = both(le(c.s, zero), lt(delta, zero));  // not in contact
  const M broken = lt(delta, mul(set1(-0.75 * p.jkr_c), s_f));
  touch = andnot(either(apart, broken), c.use);
  // the start: the quadratic (or linear) extrapolation of the last roots when it lies above s_f
  const V e = pick(gt(c.s_prev2, zero), add(mul(set1(3.0), sub(c.s, c.s_prev)), c.s_prev2),
                   sub(mul(set1(2.0), c.s), c.s_prev));
  V s = pick(both(gt(c.s_prev, zero), gt(e, s_f)), e, c.s);
  // jkr_root: a start not above s_f begins from cbrt(rc) + (R* max(delta, 0))^(1/4)
  const V rd = mul(set1(r_star), delta);
  const M cold = both(touch, ngt(s, s_f));
  if (bits(cold)) {
    const V dpos = pick(lt(delta, zero), zero, delta);
    s = pick(cold, add(add(set1(std::cbrt(rc)), sqrt(sqrt(mul(set1(r_star), dpos)))), set1(1e-300)), s);
  }
  V root = s;
  int open = bits(touch);
  for (int it = 0; it < 60 && open; ++it) {
    const M on = mask(open);
    const V s2 = mul(s, s);
    const V fp = sub(mul(mul(set1(4.0), s2), s), vrc);
    const M flat = both(on, le(fp, zero));  // returns s_f
    const V ds = div(sub(sub(mul(s2, s2), mul(vrc, s)), rd), fp);
    const V sn = sub(s, ds);
    const M below = andnot(flat, both(on, lt(sn, s_f)));  // returns s_f
    const M conv = andnot(either(flat, below),
                          both(on, le(mul(mul(mul(set1(6.0), s2), ds), ds), mul(mul(set1(1e-13), sn), fp))));
    root = pick(either(flat, below), s_f, root);
    const M moved = andnot(either(flat, below), on);
    s = pick(moved, sn, s);
    root = pick(moved, sn, root);
    open &= ~bits(either(either(flat, below), conv));
  }
  sqrt_a = root;
  a = mul(root, root);
  const V s3 = mul(a, root);
  const V f = sub(div(mul(mul(set1((4.0 / 3.0) * p.e_star), s3), s3), set1(r_star)), mul(set1(p.jkr_k), s3));
  fn = pick(touch, add(zero, f), zero);  // 0 + f, as the scalar c.fn += f
  const V lf = add(f, set1(3 * std::numbers::pi * p.work * r_star));
  load = abs(lf);  // |F + 2 F_c|
  out.s = pick(touch, root, c.s);
  out.s_prev = pick(touch, c.s, c.s_prev);
  out.s_prev2 = pick(touch, c.s_prev, c.s_prev2);
  out.jkr_sf = pick(touch, s_f, c.jkr_sf);
}

// memo: the pair constants for (p, ri, rj), the same in all lanes, but for those in c (inv_m, damping,
// mindlin).
template <unsigned F>
DPIFLOW_LANE_FN void lane_kernel(const LaneContact& c, const PairMemo& memo, const PairParams& p,
                                 const LoopConstants& lc, LaneResult& r) {
  const double ri = memo.ri, rj = memo.rj;
  const V zero = set1(0.0);
  const V n0 = c.n0, n1 = c.n1, n2 = c.n2;
  const V delta = neg(c.gap);
  r.delta = delta;
  M touch;
  V a, sqrt_a, load, fn;
  if constexpr ((F & kJkr) != 0) {
    jkr_lanes(c, delta, memo.r_star, p, r, touch, a, sqrt_a, load, fn);
  } else {
    touch = nle(delta, zero);
    a = sqrt(mul(set1(memo.r_star), delta));
    sqrt_a = sqrt(a);
    load = mul(mul(set1((4.0 / 3.0) * p.e_star), a), delta);
    fn = pick(touch, load, zero);
  }
  r.touch = touch;
  // relative velocity at the contact point: v_i - v_j - (r_i w_i + r_j w_j) x n
  const V vri = set1(ri), vrj = set1(rj);
  const V s0 = add(mul(vri, c.wi0), mul(vrj, c.wj0));
  const V s1 = add(mul(vri, c.wi1), mul(vrj, c.wj1));
  const V s2 = add(mul(vri, c.wi2), mul(vrj, c.wj2));
  const V vr0 = sub(sub(c.vi0, c.vj0), sub(mul(s1, n2), mul(s2, n1)));
  const V vr1 = sub(sub(c.vi1, c.vj1), sub(mul(s2, n0), mul(s0, n2)));
  const V vr2 = sub(sub(c.vi2, c.vj2), sub(mul(s0, n1), mul(s1, n0)));
  const V vn = dot(vr0, vr1, vr2, n0, n1, n2);
  r.approach = set1(-1.0);
  if (lc.watch_approach) {
    V u = mul(mul(mul(set1(0.8), load), delta), c.inv_m);
    if constexpr ((F & kJkr) != 0) u = pick(lt(zero, u), u, zero);  // std::max(0.0, u)
    const V in_contact = add(mul(vn, vn), u);
    const V ap = dot(sub(c.vj0, c.vi0), sub(c.vj1, c.vi1), sub(c.vj2, c.vi2), n0, n1, n2);
    r.approach = pick(touch, in_contact, pick(gt(ap, zero), mul(ap, ap), r.approach));
  }
  if constexpr ((F & kDamping) != 0) fn = pick(touch, sub(fn, mul(mul(c.damping, sqrt_a), vn)), fn);
  V ft0 = zero, ft1 = zero, ft2 = zero;
  r.xi0 = c.xi0;
  r.xi1 = c.xi1;
  r.xi2 = c.xi2;
  if constexpr ((F & kMindlin) != 0) {
    // mindlin_xyz: rotate the old spring into the tangent plane keeping its length, add v_t dt, then stick,
    // slip, or no spring
    const V vt0 = sub(vr0, mul(vn, n0)), vt1 = sub(vr1, mul(vn, n1)), vt2 = sub(vr2, mul(vn, n2));
    V x0 = c.xi0, x1 = c.xi1, x2 = c.xi2;
    const V old_len2 = dot(x0, x1, x2, x0, x1, x2);
    const V xn = dot(x0, x1, x2, n0, n1, n2);
    const V y0 = sub(x0, mul(xn, n0)), y1 = sub(x1, mul(xn, n1)), y2 = sub(x2, mul(xn, n2));
    const V pl2 = dot(y0, y1, y2, y0, y1, y2);
    const V kr = sqrt(div(old_len2, pl2));
    const M rot = gt(old_len2, zero), planar = gt(pl2, zero);
    x0 = pick(rot, pick(planar, mul(y0, kr), zero), x0);
    x1 = pick(rot, pick(planar, mul(y1, kr), zero), x1);
    x2 = pick(rot, pick(planar, mul(y2, kr), zero), x2);
    const V vdt = set1(lc.dt);
    x0 = add(x0, mul(vt0, vdt));
    x1 = add(x1, mul(vt1, vdt));
    x2 = add(x2, mul(vt2, vdt));
    const double mu = p.mu_s;
    const M none = mu <= 0 ? all_ones() : le(load, zero);
    const V ml = mul(set1(mu), load);
    const V inv_xi_max = div(mul(set1(8.0 * p.g_star), a), mul(set1(1.5), ml));
    const V len2 = dot(x0, x1, x2, x0, x1, x2);
    const V cd = mul(c.mindlin, sqrt_a);
    const M slack = le(len2, zero);
    const V len = sqrt(len2);
    const V u = mul(len, inv_xi_max);
    const M stick = lt(u, set1(1.0));
    const V rs = sub(set1(1.0), u);
    const V sr = sqrt(rs);
    const V nfs = neg(div(mul(ml, sub(set1(1.0), mul(rs, sr))), len));
    const V fd = mul(cd, sqrt(sr));
    const V kc = div(set1(1.0), u);  // slip: |xi| clamped to xi_max
    const V c0 = mul(x0, kc), c1 = mul(x1, kc), c2 = mul(x2, kc);
    const V nfc = neg(mul(ml, inv_xi_max));
    V f0 = pick(stick, sub(mul(nfs, x0), mul(fd, vt0)), mul(nfc, c0));
    V f1 = pick(stick, sub(mul(nfs, x1), mul(fd, vt1)), mul(nfc, c1));
    V f2 = pick(stick, sub(mul(nfs, x2), mul(fd, vt2)), mul(nfc, c2));
    const V ncd = neg(cd);
    f0 = pick(slack, mul(ncd, vt0), f0);
    f1 = pick(slack, mul(ncd, vt1), f1);
    f2 = pick(slack, mul(ncd, vt2), f2);
    const M cleared = either(slack, none);
    ft0 = pick(touch, pick(none, zero, f0), zero);
    ft1 = pick(touch, pick(none, zero, f1), zero);
    ft2 = pick(touch, pick(none, zero, f2), zero);
    r.xi0 = pick(touch, pick(cleared, zero, pick(stick, x0, c0)), c.xi0);
    r.xi1 = pick(touch, pick(cleared, zero, pick(stick, x1, c1)), c.xi1);
    r.xi2 = pick(touch, pick(cleared, zero, pick(stick, x2, c2)), c.xi2);
  }
  V m0 = zero, m1 = zero, m2 = zero;
  if constexpr ((F & kRolling) != 0) {
    // rolling_xyz
    const V wr0 = sub(c.wi0, c.wj0), wr1 = sub(c.wi1, c.wj1), wr2 = sub(c.wi2, c.wj2);
    const V wd = dot(wr0, wr1, wr2, n0, n1, n2);
    const V wt0 = sub(wr0, mul(wd, n0)), wt1 = sub(wr1, mul(wd, n1)), wt2 = sub(wr2, mul(wd, n2));
    const V wn = sqrt(dot(wt0, wt1, wt2, wt0, wt1, wt2));
    V m = mul(set1(p.mu_r * memo.r_star), load);
    const V q = mul(c.iis, set1(lc.dt));
    m = pick(both(gt(c.iis, zero), gt(mul(m, q), wn)), div(wn, q), m);
    const V veps = set1(effects::kRollingOmegaEps);
    const V kk = div(neg(m), pick(lt(wn, veps), veps, wn));
    const M roll = both(touch, nle(wn, zero));  // wn <= 0: no torque
    m0 = pick(roll, mul(kk, wt0), zero);
    m1 = pick(roll, mul(kk, wt1), zero);
    m2 = pick(roll, mul(kk, wt2), zero);
  }
  if constexpr ((F & kVdw) != 0) {
    if (p.hamaker > 0) {
      // vdw_sphere_sphere at h_eff = max(gap, h_min); the memo's value at h_min
      const V hmin = set1(lc.h_min);
      const V h = pick(lt(c.gap, hmin), hmin, c.gap);
      const V s = add(add(mul(h, h), mul(set1(2 * ri), h)), mul(set1(2 * rj), h));
      const V t = add(s, set1(4 * ri * rj));
      const double r13 = ri * ri * ri, r23 = rj * rj * rj;
      const V num = mul(set1(p.hamaker / 6.0 * 64.0 * r13 * r23), add(add(h, vri), vrj));
      const V fv = pick(eq(h, hmin), set1(memo.vdw_min), div(num, mul(mul(mul(s, s), t), t)));
      fn = pick(le(c.gap, set1(lc.h_cut)), sub(fn, fv), fn);
    }
  }
  r.f0 = add(mul(fn, n0), ft0);
  r.f1 = add(mul(fn, n1), ft1);
  r.f2 = add(mul(fn, n2), ft2);
  // torque of ft about each centre: -(n x ft) r, plus the rolling torque
  const V q0 = neg(sub(mul(n1, ft2), mul(n2, ft1)));
  const V q1 = neg(sub(mul(n2, ft0), mul(n0, ft2)));
  const V q2 = neg(sub(mul(n0, ft1), mul(n1, ft0)));
  r.ti0 = add(mul(vri, q0), m0);
  r.ti1 = add(mul(vri, q1), m1);
  r.ti2 = add(mul(vri, q2), m2);
  r.tj0 = sub(mul(vrj, q0), m0);
  r.tj1 = sub(mul(vrj, q1), m1);
  r.tj2 = sub(mul(vrj, q2), m2);
}

// NOLINTEND
