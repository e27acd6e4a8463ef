#!/usr/bin/env python3
"""Mutation check of the force loop's lanes (stages/dem/lane_kernel.inc, force_lanes.inc, lane_ops8.hpp,
lane_ops16.hpp, range_lanes.hpp, force_loop.hpp's lane passes, integrator_lanes.inc, effects/drag_lanes.inc
and the list's wide rebuild test): each mutation below breaks one branch or one ordering of the lane code (the .inc
files are the code of every width; lane_ops8.hpp's mutations break the eight- and sixteen-lane widths,
lane_ops16.hpp's the sixteen-lane one, for those comparisons to catch); the bit-for-bit
comparison in tests/dem/force_lanes_test.cpp (Lanes.*) has to fail for it ("CAUGHT"). A mutation it does not
notice ("SURVIVED") is a path the test scene does not reach. Not part of ctest (each mutation rebuilds
test_dem, ~1.5 min).

    cp -r REPO /tmp/lanes-src && cmake -S /tmp/lanes-src -B /tmp/lanes-build -DCMAKE_BUILD_TYPE=RelWithDebInfo
    python3 tests/dem/lanes_mutations.py /tmp/lanes-src /tmp/lanes-build [NAME ...]   # NAMEs in that order

It edits the copy in SRC (restoring each file after its mutation), never the repository it is run from.
"""
import subprocess
import sys

if len(sys.argv) < 3:
    sys.exit(__doc__)
SRC, BUILD = sys.argv[1], sys.argv[2]
S = SRC + '/stages/dem/'
K = S + 'lane_kernel.inc'
L = S + 'force_lanes.inc'
O8 = S + 'lane_ops8.hpp'
O16 = S + 'lane_ops16.hpp'
FL = S + 'force_loop.hpp'
R = S + 'range_lanes.hpp'
N = S + 'neighbor_list.cpp'
I = S + 'integrator_lanes.inc'
D = S + 'effects/drag_lanes.inc'
# (file, name, original text, mutated text)
M=[
 (L,'pair-backed','if (embedded_[i]) backed_[j] = 1;\n        if (embedded_[j]) backed_[i] = 1;','(void)i;\n        (void)j;'),
 (L,'pair-torque-j','tpj[1] += tj[1][l];','tpj[1] += ti[1][l];'),
 (L,'pair-order','    fj[0] -= f[0][l];','    fj[0] = fj[0] - f[0][l] * 1.0000000000000002;'),
 (L,'carrier-order','fl[0] = minus_in_order(fl[0], r.f0);','fl[0] = fl[0] - max_of(r.f0) * 4;'),
 (L,'carrier-key','if (bits(same) != kAll) return false;','(void)same;'),
 (L,'approach-max','if (m >= 0) om.approach2 = std::max(om.approach2, m);','if (m >= 0) om.approach2 = std::max(om.approach2, 0.999 * m);'),
 (L,'inactive-spring','pick(keep, r.xi0, c.xi0)','r.xi0'),
 (FL,'carrier-gone','if (lh[i].live) release(lh[i], nullptr, static_cast<int>(i), static_cast<int>(L));\n            }','(void)i;\n            }'),
 (K,'vdw-beyond','add(add(h, vri), vrj)','add(vri, vrj)'),
 (K,'jkr-guess','add(mul(set1(3.0), sub(c.s, c.s_prev)), c.s_prev2)','add(mul(set1(2.0), sub(c.s, c.s_prev)), c.s_prev2)'),
 (K,'jkr-conv','mul(mul(set1(1e-13), sn), fp)','mul(mul(set1(1e-10), sn), fp)'),
 (K,'jkr-load','set1(3 * std::numbers::pi * p.work * r_star)','set1(2 * std::numbers::pi * p.work * r_star)'),
 (K,'jkr-shift','out.s_prev2 = pick(touch, c.s_prev, c.s_prev2);','out.s_prev2 = c.s_prev2;'),
 (K,'jkr-cold','set1(1e-300)','set1(1e-9)'),
 (D,'drag','div(set1(4.8), sqrt(re))','div(set1(4.81), sqrt(re))'),
 (I,'integrator','store3(x, add(x0, mul(d, v0)), add(x1, mul(d, v1)), add(x2, mul(d, v2)));','store3(x, add(x0, mul(d, v0)), add(x1, mul(d, v2)), add(x2, mul(d, v2)));'),
 (I,'kick-max','m = pick(gt(s, m), s, m);','m = s;'),
]
M += [
 (K,'stick','sub(mul(nfs, x0), mul(fd, vt0))','sub(mul(nfs, x0), mul(fd, vt1))'),
 (K,'slip','mul(nfc, c0)','mul(nfc, x0)'),
 (K,'slack','f0 = pick(slack, mul(ncd, vt0), f0);','f0 = pick(slack, f0, f0);'),
 (K,'rotation','pick(planar, mul(y0, kr), zero)','pick(planar, y0, zero)'),
 (K,'rolling-limit','div(wn, q), m)','wn, m)'),
 (K,'rolling-eps','pick(lt(wn, veps), veps, wn)','pick(lt(wn, veps), wn, wn)'),
 (K,'vdw-hmin','set1(memo.vdw_min)','set1(memo.vdw_min * 1.0000001)'),
 (K,'approach-apart','mul(ap, ap), r.approach','ap, r.approach'),
 (K,'approach-touch','mul(mul(mul(set1(0.8), load), delta), c.inv_m)','mul(mul(mul(set1(0.8), load), delta), mul(c.inv_m, set1(1.01)))'),
 (K,'damping','mul(mul(c.damping, sqrt_a), vn)','mul(c.damping, vn)'),
 (K,'torque','r.ti0 = add(mul(vri, q0), m0);','r.ti0 = sub(mul(vri, q0), m0);'),
 (K,'carrier-torque','r.tj0 = sub(mul(vrj, q0), m0);','r.tj0 = add(mul(vrj, q0), m0);'),
 (L,'release-in-range','if (!(touching & (1 << k)) && h[k]->live) return false;','(void)0;'),
 (R,'carrier-self','if (self - i < 8) keep &= ~(1u << (self - i));','(void)self;'),
 (L,'pinch','        to_embed_.push_back(static_cast<int>(i));','        (void)0;'),
 (R,'carrier-skip-embedded','static_cast<unsigned>(in) & ~static_cast<unsigned>(_pext_u64(w, 0x0101010101010101ull));','static_cast<unsigned>(in);'),
 (N,'rebuild-wide-max','top1 = maximum(e, top1);','top1 = top1;'),
 (L,'pair-release','if (!(touching & (1 << l)) && h[l]->live) return 0;','(void)0;'),
 (L,'pair-kind','const int kind = (bits(same_size) & same_material) | 1;','const int kind = kAll;'),
 (L,'pair-key-a','(bits(both(eq(inv_m, set1(inv_m0)), eq(mi, set1(mi0)))) & kind) | 1;','kind | 1;'),
 (L,'pair-key-b','c.damping = pick(b, set1(memo_b.damping), set1(memo.damping));','c.damping = set1(memo.damping);'),
 (L,'pair-partial','  for (int l = 0; l < taken; ++l) {\n    double* fi','  for (int l = 0; l < W; ++l) {\n    double* fi'),
 (L,'pair-partial-history','store_history<F>(h, mask(act), c, r, w4);','store_history<F>(h, all_ones(), c, r, w4);'),
 (L,'pair-partial-live','  for (int l = 0; l < taken; ++l)\n    if (touching & (1 << l)) h[l]->live = true;','  for (int l = 0; l < W; ++l)\n    if (bits(r.touch) & (1 << l)) h[l]->live = true;'),
]
M += [
 (O8,'w8-minus-order','lanes::minus_in_order(lanes::minus_in_order(acc, low(v)), high(v))','lanes::minus_in_order(lanes::minus_in_order(acc, high(v)), low(v))'),
 (O8,'w8-plus-order','lanes::plus_in_order(lanes::plus_in_order(acc, low(v)), high(v))','lanes::plus_in_order(lanes::plus_in_order(acc, high(v)), low(v))'),
 (O8,'w8-max','return lanes::max_of(_mm256_max_pd(low(v), high(v)));','return lanes::max_of(low(v));'),
 (O8,'w8-rows','lanes::rows4(r[4], r[5], r[6], r[7], x1, y1, z1, w1);','lanes::rows4(r[4], r[5], r[7], r[6], x1, y1, z1, w1);'),
 (O8,'w8-store-rows','lanes::store_rows4(r[4], r[5], r[6], r[7]','lanes::store_rows4(r[4], r[6], r[5], r[7]'),
 (O8,'w8-store3','lanes::store3(p + 12, high(x), high(y), high(z));','lanes::store3(p + 12, high(x), high(z), high(y));'),
 (O8,'w8-pick','return _mm512_mask_blend_pd(m, a, b);','return _mm512_mask_blend_pd(static_cast<__mmask8>(m & 0x7F), a, b);'),
 (O8,'w8-gather','y = gather(p + 1, idx3);\n  z = gather(p + 2, idx3);\n}\nDPIFLOW_AVX512','y = gather(p + 2, idx3);\n  z = gather(p + 2, idx3);\n}\nDPIFLOW_AVX512'),
]
M += [
 (O16,'w16-minus-order','w8::minus_in_order(w8::minus_in_order(acc, v.lo), v.hi)','w8::minus_in_order(w8::minus_in_order(acc, v.hi), v.lo)'),
 (O16,'w16-mask','w8::mask((bits >> 8) & 0xFF)','w8::mask(bits & 0xFF)'),
 (O16,'w16-bits','w8::bits(m.lo) | (w8::bits(m.hi) << 8)','w8::bits(m.lo) | (w8::bits(m.lo) << 8)'),
 (O16,'w16-rows','w8::rows(r + 8, x.hi, y.hi, z.hi, w.hi);','w8::rows(r, x.hi, y.hi, z.hi, w.hi);'),
 (O16,'w16-store-rows','w8::store_rows(r + 8, x.hi, y.hi, z.hi, w.hi);','w8::store_rows(r + 8, x.hi, z.hi, y.hi, w.hi);'),
 (O16,'w16-gather-int','return {w8::gather_int(p, idx.lo), w8::gather_int(p, idx.hi)};','return {w8::gather_int(p, idx.lo), w8::gather_int(p, idx.lo)};'),
 (R,'wall-fixed','const unsigned keep = ~static_cast<unsigned>(gt(gap, vrange)) & ~fix & 0xFFu;','const unsigned keep = ~static_cast<unsigned>(gt(gap, vrange)) & 0xFFu;'),
 (FL,'wall-gone','if (wh[i].live) release(wh[i], nullptr, static_cast<int>(i), wid);','(void)i;'),
 (O16,'w16-max','return std::max(w8::max_of(v.lo), w8::max_of(v.hi));','return w8::max_of(v.lo);'),
]
only = sys.argv[3:]
unknown = [n for n in only if n not in {m[1] for m in M}]
if unknown:
    sys.exit('unknown mutation(s): ' + ' '.join(unknown))
if only:  # in the order given
    M = [m for n in only for m in M if m[1] == n]
survived = 0
for F, name, a, b in M:
    orig = open(F).read()
    if orig.count(a) != 1:
        print(name, 'PATTERN NOT FOUND ONCE', orig.count(a), flush=True)
        continue
    try:
        open(F, 'w').write(orig.replace(a, b))
        r = subprocess.run(['cmake', '--build', BUILD, '-j2', '--target', 'test_dem'], capture_output=True, text=True)
        if r.returncode:
            print(name, 'BUILD FAILED', [l for l in r.stdout.splitlines() if 'error' in l][:2], flush=True)
            continue
        t = subprocess.run([BUILD + '/tests/test_dem', '--gtest_filter=Lanes*'], capture_output=True, text=True)
        caught = t.returncode != 0
        survived += 0 if caught else 1
        print(name, 'CAUGHT' if caught else 'SURVIVED', flush=True)
    finally:
        open(F, 'w').write(orig)
sys.exit(1 if survived else 0)
