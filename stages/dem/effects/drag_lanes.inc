// Drag::di_felice_lanes written once for both lane widths: included by drag.cpp with DPIFLOW_LANE_NS = w4
// (AVX2) or w8 (AVX-512) and DPIFLOW_LANE_TARGET that width's attribute. Not a header of its own.
// NOLINTBEGIN

// The scalar loop's arithmetic in its order per lane (the same bits): the profile's clamp as std::clamp, the
// lanes with |u - v| = 0 (ss <= 0) and those of fixed particles left alone.
template <bool Shear>
DPIFLOW_LANE_TARGET bool Drag::di_felice_lanes(Particles& p, std::size_t i, double d, double re_per_s,
                                               double f_per_cd, double slip_f,
                                               std::integral_constant<int, lanes::DPIFLOW_LANE_NS::W>) const {
  using namespace lanes::DPIFLOW_LANE_NS;
  const V r = load(p.radius.data() + i);
  if (bits(eq(mul(set1(2.0), r), set1(d))) != kAll) return false;
  const Vec3& uo = Shear ? shear_->u_outer() : uniform_->velocity();
  V u0 = set1(uo.x()), u1 = set1(uo.y()), u2 = set1(uo.z());
  if constexpr (Shear) {
    const Vec3 &o = shear_->origin(), &nn = shear_->normal();
    V x0, x1, x2;
    load3(p.x[0].data() + 3 * i, x0, x1, x2);
    const V y = dot(sub(x0, set1(o.x())), sub(x1, set1(o.y())), sub(x2, set1(o.z())), set1(nn.x()),
                    set1(nn.y()), set1(nn.z()));
    const V q = div(y, set1(shear_->thickness()));
    const V zero = set1(0.0), one = set1(1.0);
    const V k = pick(lt(q, zero), zero, pick(lt(one, q), one, q));  // std::clamp(q, 0, 1)
    u0 = mul(u0, k);
    u1 = mul(u1, k);
    u2 = mul(u2, k);
  }
  V v0, v1, v2;
  load3(p.v[0].data() + 3 * i, v0, v1, v2);
  const V s0 = sub(u0, v0), s1 = sub(u1, v1), s2 = sub(u2, v2);
  const V ss = dot(s0, s1, s2, s0, s1, s2);
  int free = 0;
  for (int k = 0; k < W; ++k) free |= p.fixed[i + static_cast<std::size_t>(k)] ? 0 : 1 << k;
  const M moving = both(nle(ss, set1(0.0)), mask(free));
  const V s = sqrt(ss);
  const V re = mul(set1(re_per_s), s);
  const V c = add(set1(0.63), div(set1(4.8), sqrt(re)));
  V fd = mul(mul(mul(c, c), set1(f_per_cd)), s);
  if (cunningham_) fd = mul(fd, set1(slip_f));
  double* f = p.f[0].data() + 3 * i;
  V f0, f1, f2;
  load3(f, f0, f1, f2);
  store3(f, pick(moving, add(f0, mul(fd, s0)), f0), pick(moving, add(f1, mul(fd, s1)), f1),
         pick(moving, add(f2, mul(fd, s2)), f2));
  return true;
}

// NOLINTEND
