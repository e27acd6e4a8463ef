#include "stages/dem/system.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "engine/core/registry.hpp"
#include "engine/core/stage.hpp"
#include "stages/dem/effects/registry.hpp"
#include "stages/dem/force_loop.hpp"
#include "stages/dem/integrator_lanes.hpp"

namespace dpiflow::dem {
namespace {

using ForceFn = void (System::*)();

template <unsigned F>
constexpr ForceFn pick() {
#ifdef DPIFLOW_DEM_ONLY_CONTACT
  // the benchmark's comparison build: only hertz, damping and mindlin exist
  if constexpr (valid_flags(F) && (F & ~(kHertz | kDamping | kMindlin)) == 0)
    return &System::compute_forces<F>;
  else
    return nullptr;
#else
  if constexpr (valid_flags(F))
    return &System::compute_forces<F>;
  else
    return nullptr;
#endif
}

template <unsigned... I>
constexpr std::array<ForceFn, sizeof...(I)> make_table(std::integer_sequence<unsigned, I...>) {
  return {pick<I>()...};
}

const std::array<ForceFn, kFlagCombos>& force_table() {
  static const auto table = make_table(std::make_integer_sequence<unsigned, kFlagCombos>{});
  return table;
}

#if defined(__x86_64__) && defined(__GNUC__)
// The force loop's lane width: the widest of 16 and 8 (AVX-512 F, DQ, VL and BMI2) and 4 (AVX2) that the
// CPU has and neither the option nor the environment's DPIFLOW_LANES caps below; 0 = the scalar loops.
int widest_lanes(int option, const char* env) {
  int cap = option;
  if (env && *env) {
    const std::string e(env);
    if (e == "0" || e == "4" || e == "8" || e == "16")
      cap = std::min(cap, std::stoi(e));
    else if (e != "1")  // 1: on, the widest (as before there were several widths)
      throw std::invalid_argument(
          "DPIFLOW_LANES must be 0, 4, 8 or 16 (the widest lanes to use; 1 = the widest), got '" + e + "'");
  }
  const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("bmi2");
  if (cap >= 16 && avx512) return 16;
  if (cap >= 8 && avx512) return 8;
  if (cap >= 4 && __builtin_cpu_supports("avx2")) return 4;
  return 0;
}
#endif

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(4);
  o << v;
  return o.str();
}

}  // namespace

void System::add_wall(std::shared_ptr<const WallSurface> s, int material, std::string name) {
  walls_.push_back({std::move(s), material, std::move(name)});
}

void System::set_effects(const std::vector<std::string>& names) {
  flags_ = 0;
  body_.clear();
  effect_names_.clear();
  for (const auto& n : names) {
    const EffectInfo* e = find_effect(n);
    if (!e) {
      std::string msg = "unknown effect '" + n + "'";
      const auto hint = nearest(n, effect_keywords());
      if (!hint.empty()) msg += " (did you mean '" + hint + "'?)";
      msg += "; known effects:";
      for (const auto& k : effect_keywords()) msg += " " + k;
      throw std::invalid_argument(msg);
    }
    if (has(n)) continue;
    effect_names_.push_back(n);
    flags_ |= e->bit;
    if (e->make) body_.push_back(e->make(options.body));
  }
  if ((flags_ & kHertz) && (flags_ & kJkr))
    throw std::invalid_argument("effects 'hertz' and 'jkr' are alternative normal laws: name one of them");
  if (!valid_flags(flags_))
    throw std::invalid_argument(
        "effects 'damping', 'mindlin' and 'rolling' act in contact: add 'hertz' or 'jkr'");
}

bool System::has(const std::string& effect) const {
  for (const auto& e : effect_names_)
    if (e == effect) return true;
  return false;
}

bool System::conservative() const {
  if (flags_ & (kDamping | kMindlin | kRolling | kJkr)) return false;
  for (const auto& b : body_)
    if (!b->conservative()) return false;
  return true;
}

void System::init(double dt) {
  if (!(dt > 0) || !std::isfinite(dt))
    throw StageError("time step must be positive and finite, got " + fmt(dt));
  dt_ = dt;
  materials.finalize();
  const std::size_t n = particles.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (particles.material[i] < 0 || particles.material[i] >= materials.size())
      throw StageError("particle " + std::to_string(i) + " has an unknown material id");
    if (!(particles.radius[i] > 0))
      throw StageError("particle " + std::to_string(i) + " has no positive radius");
  }
  for (const auto& w : walls_)
    if (w.material < 0 || w.material >= materials.size())
      throw StageError("wall '" + w.name + "' has no material");
  ForceFn fn = force_table()[log_contacts_ ? (flags_ | kLog) : flags_];
  if (!fn) throw std::invalid_argument("this build has no force loop for the requested effect combination");
  force_fn_ = fn;
  // interaction range beyond touching
  double rmin = 1e300, rmax = 0;
  for (std::size_t i = 0; i < n; ++i) {
    rmin = std::min(rmin, particles.radius[i]);
    rmax = std::max(rmax, particles.radius[i]);
  }
  range_ = 0;
  if (flags_ & kVdw) range_ = std::max(range_, options.h_cut);
  if (flags_ & kJkr) {
    // the largest JKR separation distance |delta_f| = (3/4) c s_f over the material pairs, at the largest R*
    for (int a = 0; a < materials.size(); ++a)
      for (int b = 0; b < materials.size(); ++b) {
        const auto& p = materials.pair(a, b);
        if (p.work <= 0) continue;
        const double rc = rmax * p.jkr_c;
        range_ = std::max(range_, 1.01 * 0.75 * p.jkr_c * std::cbrt(rc / 4));
      }
  }
  if (adaptive()) {
    const auto& a = options.adaptive;
    if (!(a.hertz_coefficient > 0) || !(a.steps_per_contact > 0) || !(a.growth >= 1) || !(a.lookahead >= 0))
      throw StageError(
          "adaptive time step: hertz_coefficient and steps_per_contact must be positive, growth "
          ">= 1 and lookahead >= 0");
    // non-touching pairs within the lookahead go through the kernel, so that their approach is seen
    range_ = std::max(range_, a.lookahead > 0 ? a.lookahead : 0.1 * rmin);
  }
  small_.clear();
  large_.clear();
  for (std::size_t i = 0; i < n; ++i)
    (particles.radius[i] > options.large_ratio * rmin ? large_ : small_).push_back(static_cast<int>(i));
  // the skin moves no result (every pair in range is listed, in the same order), only the cost: a rebuild
  // against a longer list to walk; one diameter halved the reference impact's 6,353 rebuilds
  // (bench/README-dem.md)
  const double skin = options.skin > 0 ? options.skin : 2.0 * rmin;
#if defined(__x86_64__) && defined(__GNUC__)
  // DPIFLOW_LANES=0, 4 or 8 in the environment caps the width for a whole run (benchmarks compare the paths)
  lanes_ = widest_lanes(options.lanes, std::getenv("DPIFLOW_LANES"));
  for (auto& b : body_) b->use_lanes(std::min(lanes_, 8));
#else
  lanes_ = 0;
#endif
  list_.configure(range_, skin);
  list_.set_wide(lanes_ >= 8);
  list_.pi.clear();
  list_.pj.clear();
  list_.hist.clear();
  list_.log.clear();
  list_.set_log(log_contacts_);
  list_.build(particles, small_);
  large_hist_.assign(large_.size(), std::vector<ContactHistory>(n));
  large_near_.assign(large_.size(), std::vector<std::uint8_t>(n, 1));  // 1: check every history at first
  wall_hist_.assign(walls_.size(), std::vector<ContactHistory>(n));
  wall_near_.assign(walls_.size(), std::vector<std::uint8_t>(n, 1));
  const std::size_t nlog = log_contacts_ ? n : 0;
  large_log_.assign(large_.size(), std::vector<ContactLogState>(nlog));
  wall_log_.assign(walls_.size(), std::vector<ContactLogState>(nlog));
  stats_ = RunStats{};
  stats_.dt_min = stats_.dt_max = dt_;
  log_.clear();
  max_overlap_ratio_ = 0;
  through_wall_ = -1;
  embedded_.assign(n, 0);
  backed_.assign(n, 0);
  to_embed_.clear();
  n_embedded_ = 0;
  pinch_on_ = options.pinch_overlap > 0 && !walls_.empty() && !large_.empty();
  initialised_ = true;
  for (std::size_t i = 0; i < n; ++i) {  // the force loop accumulates; step() clears after use
    particles.f[i].setZero();
    particles.t[i].setZero();
  }
  compute_forces_dispatch();
  energy0_ = conservative() ? total_energy() : 0;
  energy_scale_ = std::max(std::abs(energy0_), particles.kinetic_energy());
  guard();
}

void System::compute_forces_dispatch() {
  (this->*force_fn_)();
}

void System::release(ContactHistory& h, ContactLogState* lg, int i, int j) {  // on live histories only
  if (lg) {
    if (lg->t_start >= 0 && log_contacts_)
      log_.push_back({i, j, lg->t_start, time_, lg->peak_overlap, lg->peak_force});
    *lg = ContactLogState{};
  }
  h = ContactHistory{};
}

void System::embed(std::size_t i) {
  if (embedded_[i]) return;
  auto& P = particles;
  embedded_[i] = 1;
  ++n_embedded_;
  P.fixed[i] = 1;
  P.inv_mass[i] = 0;
  P.inv_inertia[i] = 0;
  P.v[i].setZero();
  P.w[i].setZero();
  for (std::size_t l = 0; l < large_.size(); ++l)
    release(large_hist_[l][i], large_log_[l].empty() ? nullptr : &large_log_[l][i], static_cast<int>(i),
            large_[l]);
}

void System::step() {
  auto& P = particles;
  const std::size_t n = P.size();
  const double hdt = 0.5 * dt_;
  // On packed components (particles.hpp), the same arithmetic as the Vec3 form. The forces and torques are
  // cleared here, after their last use, for the force loop to accumulate into.
  const double dt = dt_;
  double* x = P.x.data()->data();
  double* v = P.v.data()->data();
  double* w = P.w.data()->data();
  double* f = P.f.data()->data();
  double* t = P.t.data()->data();
  const double* im = P.inv_mass.data();
  const double* ii = P.inv_inertia.data();
  std::size_t start = 0;  // the particles before it went through the lanes (integrator_lanes.hpp)
#if DPIFLOW_LANES
  if (lanes_ >= 8) {
    start = n - n % 8;
    lanes::w8::kick_drift_lanes(P, start, hdt, dt);
  } else if (lanes_ >= 4) {
    start = n - n % 4;
    lanes::w4::kick_drift_lanes(P, start, hdt, dt);
  }
#endif
  for (std::size_t i = start; i < n; ++i) {
    const double a = hdt * im[i], b = hdt * ii[i];
    double* vi = v + 3 * i;
    double* wi = w + 3 * i;
    double* xi = x + 3 * i;
    double* fi = f + 3 * i;
    double* ti = t + 3 * i;
    const double v0 = vi[0] + a * fi[0], v1 = vi[1] + a * fi[1], v2 = vi[2] + a * fi[2];
    vi[0] = v0;
    vi[1] = v1;
    vi[2] = v2;
    wi[0] += b * ti[0];
    wi[1] += b * ti[1];
    wi[2] += b * ti[2];
    xi[0] += dt * v0;
    xi[1] += dt * v1;
    xi[2] += dt * v2;
    fi[0] = fi[1] = fi[2] = 0;
    ti[0] = ti[1] = ti[2] = 0;
  }
  time_ += dt_;
  if (list_.needs_rebuild(P)) list_.build(P, small_);
  compute_forces_dispatch();
  // the second half-kick; with the adaptive step it also finds the largest speed (adapt_step)
  auto kick = [&](auto track) {
    double v2 = 0;
#if DPIFLOW_LANES
    if (lanes_ >= 8)
      v2 = lanes::w8::kick_lanes(P, start, hdt, decltype(track)::value);
    else if (lanes_ >= 4)
      v2 = lanes::w4::kick_lanes(P, start, hdt, decltype(track)::value);
#endif
    for (std::size_t i = start; i < n; ++i) {
      const double a = hdt * im[i], b = hdt * ii[i];
      double* vi = v + 3 * i;
      double* wi = w + 3 * i;
      const double* fi = f + 3 * i;
      const double* ti = t + 3 * i;
      const double v0 = vi[0] + a * fi[0], v1 = vi[1] + a * fi[1], v2i = vi[2] + a * fi[2];
      vi[0] = v0;
      vi[1] = v1;
      vi[2] = v2i;
      wi[0] += b * ti[0];
      wi[1] += b * ti[1];
      wi[2] += b * ti[2];
      if constexpr (decltype(track)::value) v2 = std::max(v2, v0 * v0 + v1 * v1 + v2i * v2i);
    }
    return v2;
  };
  const double v2max = adaptive() ? kick(std::true_type{}) : kick(std::false_type{});
  double v_max = root(v2max);
  if (global_damping_ > 0) {
    const double k = std::exp(-global_damping_ * dt_);
    for (std::size_t i = 0; i < n; ++i) {
      P.v[i] *= k;
      P.w[i] *= k;
    }
    v_max *= k;
  }
  ++stats_.steps;
  stats_.particle_steps += static_cast<double>(n);
  if (adaptive()) {
    stats_.dt_min = std::min(stats_.dt_min, dt);
    stats_.dt_max = std::max(stats_.dt_max, dt);
    adapt_step(v_max);
  }
  stats_.rebuilds = list_.builds();
  if (options.guard_interval > 0 && stats_.steps % options.guard_interval == 0) guard();
}

void System::run(long steps, const std::function<bool(const System&)>& every_step) {
  for (long s = 0; s < steps; ++s) {
    step();
    if (every_step && !every_step(*this)) break;
  }
}

void System::adapt_step(double v_max) {
  const auto& a = options.adaptive;
  double dt = a.cap;
  if (approach_ > 0) dt = std::min(dt, a.hertz_coefficient * std::pow(approach_, -0.2) / a.steps_per_contact);
  if (v_max > 0) dt = std::min(dt, range_ / (2 * v_max));
  dt = std::min(dt, a.growth * dt_);
  // a non-finite speed leaves the step alone: the guard reports the particle
  if (dt > 0 && std::isfinite(dt)) dt_ = dt;
}

void System::run_until(double t_end) {
  while (time_ < t_end - 0.5 * dt_) step();
}

void System::guard() const {
  const auto& P = particles;
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (!P.x[i].allFinite() || !P.v[i].allFinite() || !P.w[i].allFinite())
      throw StageError("guard: particle " + std::to_string(i) +
                       " has a non-finite position, velocity or spin at t = " + fmt(time_) + " s (step " +
                       std::to_string(stats_.steps) + "); the time step " + fmt(dt_) +
                       " s is probably too large for the contact stiffness");
  }
  if (through_wall_ >= 0) {
    const auto i = static_cast<std::size_t>(through_wall_);
    for (int l : large_) {
      const auto L = static_cast<std::size_t>(l);
      if (L != i && (P.x[i] - P.x[L]).norm() < P.radius[i] + P.radius[L])
        throw StageError(
            "guard: particle " + std::to_string(i) + " (radius " + fmt(P.radius[i]) +
            " m) is pinched between body " + std::to_string(l) + " (radius " + fmt(P.radius[L]) +
            " m) and wall '" + walls_[static_cast<std::size_t>(through_wall_id_)].name +
            "' at t = " + fmt(time_) +
            " s: the large body sinks deeper into the wall than the small one is thick, "
            "so its centre was pushed behind the wall; use a stiffer (physical) modulus or a lower "
            "impact velocity");
    }
    throw StageError("guard: particle " + std::to_string(i) + " (radius " + fmt(P.radius[i]) +
                     " m) passed through wall '" + walls_[static_cast<std::size_t>(through_wall_id_)].name +
                     "' at t = " + fmt(time_) +
                     " s: its centre is behind the surface; reduce the time step or stiffen the contact");
  }
  if (max_overlap_ratio_ > options.overlap_limit) {
    // a small particle pressed by a large body into a wall: say so (the same cause as a pinch through the
    // wall)
    if (overlap_j_ >= 0) {
      const auto a = static_cast<std::size_t>(overlap_i_), b = static_cast<std::size_t>(overlap_j_);
      const std::size_t i = P.radius[a] <= P.radius[b] ? a : b, L = i == a ? b : a;
      WallContact wc;
      const bool large = std::find(large_.begin(), large_.end(), static_cast<int>(L)) != large_.end();
      for (std::size_t w = 0; large && w < walls_.size(); ++w)
        if (walls_[w].surface->nearest(P.x[i], P.radius[i], 0.0, time_, wc) && wc.gap < 0)
          throw StageError("guard: particle " + std::to_string(i) + " (radius " + fmt(P.radius[i]) +
                           " m) is pinched between body " + std::to_string(L) + " (radius " +
                           fmt(P.radius[L]) + " m) and wall '" + walls_[w].name + "' at t <= " + fmt(time_) +
                           " s: its overlap with the body reached " + fmt(max_overlap_ratio_) +
                           " of its radius (limit " + fmt(options.overlap_limit) +
                           "); the large body sinks deeper into the wall than the small one is thick; use a "
                           "stiffer (physical) modulus or a lower impact velocity");
    }
    std::string other = overlap_j_ < 0
                            ? "wall '" + walls_[static_cast<std::size_t>(-1 - overlap_j_)].name + "'"
                            : "particle " + std::to_string(overlap_j_);
    throw StageError("guard: overlap of particle " + std::to_string(overlap_i_) + " with " + other +
                     " reached " + fmt(max_overlap_ratio_) + " of the smaller radius (limit " +
                     fmt(options.overlap_limit) + ") at t <= " + fmt(time_) +
                     " s; the contact is too soft for the impact or the particles were "
                     "created overlapping");
  }
  if (conservative() && initialised_) {
    const double e = total_energy();
    energy_scale_ = std::max(energy_scale_, particles.kinetic_energy());
    if (e - energy0_ > options.energy_tolerance * energy_scale_ && e - energy0_ > 1e-30)
      throw StageError("guard: energy grew from " + fmt(energy0_) + " J to " + fmt(e) +
                       " J in a conservative scene at t = " + fmt(time_) + " s (tolerance " +
                       fmt(options.energy_tolerance) + " of the energy scale): the time step " + fmt(dt_) +
                       " s does not resolve the forces");
  }
}

double System::potential_energy() const {
  double u = 0;
  const auto& P = particles;
  auto pair_u = [&](int i, int j, double gap) {
    const auto ui = static_cast<std::size_t>(i);
    const double ri = P.radius[ui];
    const bool wall = j < 0;
    const int mj =
        wall ? walls_[static_cast<std::size_t>(-1 - j)].material : P.material[static_cast<std::size_t>(j)];
    const double rj = wall ? 0 : P.radius[static_cast<std::size_t>(j)];
    const auto& p = materials.pair(P.material[ui], mj);
    const double rs = wall ? ri : ri * rj / (ri + rj);
    if (flags_ & kHertz) u += effects::hertz_energy(p.e_star, rs, -gap);
    if ((flags_ & kVdw) && p.hamaker > 0 && gap <= options.h_cut) {
      auto pot = [&](double h) {
        return wall ? effects::vdw_potential_sphere_plane(p.hamaker, ri, h)
                    : effects::vdw_potential_sphere_sphere(p.hamaker, ri, rj, h);
      };
      const double hm = options.h_min;
      const double shift = pot(options.h_cut);
      if (gap >= hm)
        u += pot(gap) - shift;
      else {
        const double fmin = wall ? effects::vdw_sphere_plane(p.hamaker, ri, hm)
                                 : effects::vdw_sphere_sphere(p.hamaker, ri, rj, hm);
        u += pot(hm) - shift + fmin * (gap - hm);
      }
    }
  };
  for_each_near(range_, pair_u);
  for (const auto& b : body_) u += b->potential(P);
  return u;
}

std::uint64_t System::history_checksum() const {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const ContactHistory& c) {
    const double d[7] = {c.xi.x(), c.xi.y(), c.xi.z(), c.s, c.s_prev, c.s_prev2, c.jkr_sf};
    const auto* b = reinterpret_cast<const unsigned char*>(d);
    for (std::size_t k = 0; k < sizeof(d); ++k) h = (h ^ b[k]) * 1099511628211ull;
    h = (h ^ (c.live ? 1u : 0u)) * 1099511628211ull;
  };
  for (const auto& c : list_.hist) mix(c);
  for (const auto& v : large_hist_)
    for (const auto& c : v) mix(c);
  for (const auto& v : wall_hist_)
    for (const auto& c : v) mix(c);
  return h;
}

void System::for_each_near(double range, const std::function<void(int, int, double)>& fn) const {
  const auto& P = particles;
  for (std::size_t k = 0; k < list_.pi.size(); ++k) {
    const auto i = static_cast<std::size_t>(list_.pi[k]), j = static_cast<std::size_t>(list_.pj[k]);
    const double gap = (P.x[i] - P.x[j]).norm() - P.radius[i] - P.radius[j];
    if (gap <= range) fn(list_.pi[k], list_.pj[k], gap);
  }
  for (std::size_t l = 0; l < large_.size(); ++l) {
    const auto L = static_cast<std::size_t>(large_[l]);
    for (std::size_t i = 0; i < P.size(); ++i) {
      if (i == L) continue;
      bool earlier = false;
      for (std::size_t q = 0; q < l; ++q)
        if (static_cast<std::size_t>(large_[q]) == i) earlier = true;
      if (earlier || embedded(i)) continue;
      const double gap = (P.x[i] - P.x[L]).norm() - P.radius[i] - P.radius[L];
      if (gap <= range) fn(static_cast<int>(i), static_cast<int>(L), gap);
    }
  }
  WallContact wc;
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (std::size_t i = 0; i < P.size(); ++i)
      if (walls_[w].surface->nearest(P.x[i], P.radius[i], range, time_, wc))
        fn(static_cast<int>(i), -1 - static_cast<int>(w), wc.gap);
}

void System::close_contact_log() {
  auto close = [&](ContactLogState& h, int i, int j) {
    if (h.t_start >= 0) log_.push_back({i, j, h.t_start, time_, h.peak_overlap, h.peak_force});
    h.t_start = -1;
  };
  for (std::size_t k = 0; k < list_.log.size(); ++k) close(list_.log[k], list_.pi[k], list_.pj[k]);
  for (std::size_t l = 0; l < large_.size(); ++l)
    for (std::size_t i = 0; i < large_log_[l].size(); ++i)
      close(large_log_[l][i], static_cast<int>(i), large_[l]);
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (std::size_t i = 0; i < wall_log_[w].size(); ++i)
      close(wall_log_[w][i], static_cast<int>(i), -1 - static_cast<int>(w));
}

}  // namespace dpiflow::dem
