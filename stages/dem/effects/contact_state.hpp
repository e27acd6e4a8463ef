// What the pair effects share while one pair (or sphere-wall contact) is evaluated. The normal force is a
// scalar along n (positive = repulsive on i), the tangential force and rolling torque are vectors.
#pragma once
#include <cmath>
#include <cstddef>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "stages/dem/material.hpp"
#include "stages/dem/particles.hpp"

namespace dpiflow::dem {

// Square root for the force loop, where every argument is >= 0 or NaN already: the same value as std::sqrt
// (IEEE sqrt is correctly rounded), without the errno check and library-call branch that -fmath-errno puts
// around each std::sqrt. On x86-64 one in-place sqrtsd: the intrinsic form (_mm_sqrt_sd on a zeroed vector)
// costs two extra moves per root, which GCC does not remove.
inline double root(double x) {
#if defined(__x86_64__) && defined(__GNUC__) && defined(__AVX__)
  asm("vsqrtsd %0, %0, %0" : "+x"(x));  // VEX form in AVX builds (DPIFLOW_NATIVE): no SSE/AVX transitions
  return x;
#elif defined(__x86_64__) && defined(__GNUC__)
  asm("sqrtsd %0, %0" : "+x"(x));
  return x;
#elif defined(__SSE2__)
  return _mm_cvtsd_f64(_mm_sqrt_sd(_mm_setzero_pd(), _mm_set_sd(x)));
#else
  return std::sqrt(x);
#endif
}

// Per-contact history, kept across neighbour rebuilds (neighbor_list.hpp carries it over). Zero (all fields
// at their defaults) = no contact: active() says whether anything has to be carried or released. One cache
// line: the force loop streams through these (the contact log's fields are kept apart, ContactLogState).
struct alignas(64) ContactHistory {
  Vec3 xi = Vec3::Zero();  // tangential spring displacement (Mindlin), m
  double s = 0;            // JKR: sqrt of the last step's contact radius (0 = not in JKR contact), m^(1/2)
  double s_prev = 0;       // JKR: the same one step earlier (0 = none): the root is extrapolated from these
  double s_prev2 = 0;      // JKR: the same two steps earlier (0 = none)
  double jkr_sf = 0;       // JKR: s_f = (R* c / 4)^(1/3) of this contact, computed when it forms
  bool live = false;       // set by the force loop while touching; cleared (with everything) on release
  bool active() const { return live || s > 0 || xi.x() != 0 || xi.y() != 0 || xi.z() != 0; }
};
static_assert(sizeof(ContactHistory) == 64, "one cache line per contact history");

// The contact log's per-contact fields, in arrays beside the histories that exist only while the log is on.
// t_start >= 0 only while the history is live (both are reset on release).
struct ContactLogState {
  double t_start = -1;      // time the contact started (-1 = not in contact)
  double peak_overlap = 0;  //
  double peak_force = 0;    // peak normal force, N
};

struct ContactRecord {
  int i = 0, j = 0;  // particles; j < 0: wall number -1-j
  double t_start = 0, t_end = 0, peak_overlap = 0, peak_force = 0;
};

// The force loop's memo of the per-pair constants of the last pair it evaluated (a local of the loop, so no
// memory traffic): consecutive pairs are mostly alike (drugs of one size on one carrier), and the same inputs
// give the same values, so a hit returns exactly what the computation would. Key: the material pair, both
// radii, 1/m_i + 1/m_j and m_i (m* when both are fixed).
struct PairMemo {
  const PairParams* p = nullptr;
  double ri = 0, rj = 0, inv_m = 0, mi = 0;
  double r_star = 0, m_star = 0;
  double damping = 0;  // damping_coefficient(p, m*)
  double mindlin = 0;  // mindlin_damping_coefficient(p, m*)
  double vdw_min = 0;  // the vdW force at h_min (when hamaker > 0)
  bool holds(const PairParams* pk, double ri_, double rj_, double inv_m_, double mi_) const {
    return p == pk && ri == ri_ && rj == rj_ && inv_m == inv_m_ && mi == mi_;
  }
};

// What the force loop's kernel reads and updates besides the pair, as locals of the loop: held in System
// members, these doubles would be reloaded (and the running maximum stored) after every force written, since
// a store through a double* may alias any double member. Copied in once per force evaluation, and the overlap
// maximum written back once.
struct LoopConstants {
  double h_cut = 0, h_min = 0, dt = 0;
  bool watch_approach = false;  // adaptive step: track the largest normal approach speed
};
struct OverlapMax {
  double ratio = 0;  // largest overlap / smaller radius so far
  int i = -1, j = 0;
  double approach2 = 0;  // adaptive step: the largest squared speed of approach so far, m^2/s^2
};
// The large body of the force loop's carrier loop (force_loop.hpp and its four-lane form, force_lanes.hpp).
struct CarrierView {
  std::size_t index = 0;  // the large body's particle index
  double x[3] = {0, 0, 0};
  double r = 0;
  const double* v = nullptr;
  const double* w = nullptr;
  double inv_m = 0, inv_i = 0;
  int material = 0;
  bool fixed = false;
  bool pinch = false;
  ContactHistory* hist = nullptr;  // its histories, one per particle
  const int* large = nullptr;      // the large bodies listed before it (a pair of two is visited once)
  std::size_t n_before = 0;
  bool large_before(std::size_t i) const {
    for (std::size_t q = 0; q < n_before; ++q)
      if (static_cast<std::size_t>(large[q]) == i) return true;
    return false;
  }
};

struct ContactState {
  const PairParams* p = nullptr;
  Vec3 n;             // unit normal, from j to i
  double delta = 0;   // overlap (= -gap)
  double r_star = 0;  // R*
  double m_star = 0;  // m*
  // outputs
  bool touching = false;
  double a = 0;            // contact radius
  double sqrt_a = 0;       // sqrt(a), set with a by the normal law (damping and friction scale with it)
  double load = 0;         // |F_cn|: the elastic load friction and rolling scale with
  double fn = 0;           // normal force along n on i
  Vec3 ft = Vec3::Zero();  // tangential force on i
};

}  // namespace dpiflow::dem
