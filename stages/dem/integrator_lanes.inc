// Velocity Verlet's two loops written once for both lane widths: included by integrator_lanes.hpp into
// namespace lanes::w4 (AVX2) and lanes::w8 (AVX-512), where W, V and the operations are that width's and
// DPIFLOW_LANE_FN / DPIFLOW_LANE_TARGET its attributes. Not a header of its own: no include guard, no
// includes.
// NOLINTBEGIN

// Half a kick of particles i .. i+W-1: v += (dt/2) f/m, w += (dt/2) t/I; returns the new v in v0, v1, v2.
DPIFLOW_LANE_FN void half_kick(Particles& P, std::size_t i, V hdt, V& v0, V& v1, V& v2) {
  const std::size_t o = 3 * i;
  double* v = P.v[0].data() + o;
  double* w = P.w[0].data() + o;
  const V a = mul(hdt, load(P.inv_mass.data() + i));
  const V b = mul(hdt, load(P.inv_inertia.data() + i));
  V f0, f1, f2, w0, w1, w2, t0, t1, t2;
  load3(v, v0, v1, v2);
  load3(P.f[0].data() + o, f0, f1, f2);
  v0 = add(v0, mul(a, f0));
  v1 = add(v1, mul(a, f1));
  v2 = add(v2, mul(a, f2));
  store3(v, v0, v1, v2);
  load3(w, w0, w1, w2);
  load3(P.t[0].data() + o, t0, t1, t2);
  store3(w, add(w0, mul(b, t0)), add(w1, mul(b, t1)), add(w2, mul(b, t2)));
}

// Particles [0, nw), nw a multiple of W: the first half-kick, the drift, and the forces and torques cleared.
DPIFLOW_LANE_TARGET inline void kick_drift_lanes(Particles& P, std::size_t nw, double hdt, double dt) {
  const V h = set1(hdt), d = set1(dt), z = set1(0.0);
  for (std::size_t i = 0; i < nw; i += W) {
    const std::size_t o = 3 * i;
    V v0, v1, v2, x0, x1, x2;
    half_kick(P, i, h, v0, v1, v2);
    double* x = P.x[0].data() + o;
    load3(x, x0, x1, x2);
    store3(x, add(x0, mul(d, v0)), add(x1, mul(d, v1)), add(x2, mul(d, v2)));
    store3(P.f[0].data() + o, z, z, z);
    store3(P.t[0].data() + o, z, z, z);
  }
}

// Particles [0, nw): the second half-kick; returns the largest |v|^2 (0 if none) when `track`. Every |v|^2 is
// >= +0, so the largest is the same in any order; a NaN is passed over, as std::max(m, NaN) = m does.
DPIFLOW_LANE_TARGET inline double kick_lanes(Particles& P, std::size_t nw, double hdt, bool track) {
  const V h = set1(hdt);
  V m = set1(0.0);
  for (std::size_t i = 0; i < nw; i += W) {
    V v0, v1, v2;
    half_kick(P, i, h, v0, v1, v2);
    if (track) {
      const V s = dot(v0, v1, v2, v0, v1, v2);
      m = pick(gt(s, m), s, m);  // (m < s) ? s : m, lane-wise; false for NaN
    }
  }
  return track ? max_of(m) : 0.0;
}

// NOLINTEND
