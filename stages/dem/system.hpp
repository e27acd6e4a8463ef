// A DEM system: particles, materials, walls, a flow, the scene's effects, the integrator and the guard.
//
//   System s;  s.materials.add(...);  s.particles.add(...);  s.add_wall(...);
//   s.set_effects({"hertz", "damping", "mindlin", "vdw"});  s.init(dt);  s.run(steps);
//
// Velocity Verlet for translation and rotation. The pair force loop is compiled once per valid effect
// combination (force_loop.hpp) and picked once, in init(): an effect the scene does not name costs nothing.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "stages/dem/effects/body_force.hpp"
#include "stages/dem/effects/contact_state.hpp"
#include "stages/dem/effects/flags.hpp"
#include "stages/dem/geometry/wall.hpp"
#include "stages/dem/material.hpp"
#include "stages/dem/neighbor_list.hpp"
#include "stages/dem/particles.hpp"

namespace dpiflow::dem {

struct WallEntry {
  std::shared_ptr<const WallSurface> surface;
  int material = 0;
  std::string name;
};

// Adaptive time step [choice] (docs/physics-stage1.md section 4: the Hertz criterion re-applied every step
// instead of once at the largest expected speed). Off while cap = 0. After each step:
//   dt = min(cap, t_c(v) / steps_per_contact, range / (2 max_i |v_i|), growth x dt)
// with t_c(v) = hertz_coefficient v^(-1/5) the shortest Hertz contact time at v, the largest speed of
// approach among the pairs the force loop evaluated: for a pair apart (within the interaction range, which
// is at least `lookahead` in this mode) its normal approach speed; for a pair in contact the speed it hit
// with, as far as an elastic contact keeps it: v^2 = v_n^2 + 2 U / m* (U the Hertz energy stored), so the
// step does not grow while a contact is being compressed. The third term keeps a pair beyond the range from
// reaching contact unseen within one step (walls are taken to be at rest). Velocity Verlet, with the step
// changed between steps.
struct AdaptiveStep {
  double cap = 0;                // largest step, s (e.g. 0.1 x the Rayleigh time); 0 = adaptive off
  double hertz_coefficient = 0;  // t_c at 1 m/s, s: t_c(v) = hertz_coefficient v^(-1/5) (timestep.hpp)
  double steps_per_contact = 30;
  double growth = 1.05;  // largest increase per step [choice]
  double lookahead = 0;  // m; 0 = 0.05 x the smallest diameter [choice]
};

struct SystemOptions {
  double h_min = 0.4e-9;       // vdW minimum separation, m [choice]
  double h_cut = 100e-9;       // vdW cut-off, m [choice]
  double skin = 0;             // Verlet skin, m; 0 = the smallest diameter (the same results at any skin)
  double large_ratio = 4;      // bodies with radius > large_ratio x the smallest radius are handled apart
  double overlap_limit = 0.5;  // guard: overlap / smaller radius
  // Pinch: a small particle pressed by a large body against a wall (or against a particle already embedded)
  // beyond this overlap with the large body, as a fraction of its own radius, is embedded in the wall: it
  // stops moving and no longer interacts with the large bodies (docs/physics-stage1.md, "pinched drug"). 0 =
  // off.
  double pinch_overlap = 0.2;      // [choice]
  int guard_interval = 100;        // steps between guard checks
  double energy_tolerance = 0.01;  // guard: allowed energy growth / energy scale, conservative scenes only
  BodyForceOptions body;           // gravity vector, flow, drag model
  AdaptiveStep adaptive;           // off by default: the step given to init() throughout
  // The widest lanes to use where the CPU has AVX-512 (F, DQ, VL, BMI2), else AVX2: the force loop takes
  // sixteen contacts at a time (two AVX-512 registers side by side, lane_ops16.hpp), eight or four, the
  // integrator, the drag and gravity eight particles or four (force_lanes.hpp, integrator_lanes.hpp): the
  // same results to the last bit as the scalar loops. 16 = the widest the CPU has, 8 = one AVX-512 register
  // at most, 4 = AVX2 at most, 0 = the scalar loops only (tests compare them; the environment variable
  // DPIFLOW_LANES=0, 4, 8 or 16 caps a run the same way, 1 = the widest).
  int lanes = 16;
};

struct RunStats {
  long steps = 0;
  long rebuilds = 0;
  double particle_steps = 0;
  double dt_min = 0, dt_max = 0;  // the smallest and largest step taken (the fixed step when not adaptive)
  long lane_batches = 0;          // batches of 4, 8 or 16 contacts the lanes took (force_lanes.hpp)
  long wide_lane_batches = 0;     // those of eight or sixteen (AVX-512)
  long paired_lane_batches = 0;   // those of sixteen (two registers side by side, lane_ops16.hpp)
  long lane_handbacks = 0;        // batches they handed back to the scalar loop
};

class System {
 public:
  Particles particles;
  MaterialTable materials;
  SystemOptions options;

  void add_wall(std::shared_ptr<const WallSurface> s, int material, std::string name = "wall");
  const std::vector<WallEntry>& walls() const { return walls_; }
  // Names from the effect table (effects/registry.hpp). Throws std::invalid_argument naming an unknown effect
  // (with a "did you mean") or an invalid combination.
  void set_effects(const std::vector<std::string>& names);
  const std::vector<std::string>& effects() const { return effect_names_; }
  bool has(const std::string& effect) const;
  // An extra body force (e.g. the coating's centripetal pull); call after set_effects().
  void add_body_force(std::unique_ptr<BodyForce> f) { body_.push_back(std::move(f)); }
  // Global velocity damping: each step v *= exp(-rate dt), w likewise (coating and relaxation only); 0 = off.
  void set_global_damping(double rate) { global_damping_ = rate; }
  unsigned flags() const { return flags_; }
  void enable_contact_log(bool on) { log_contacts_ = on; }

  // Finalises the material table, splits small / large bodies, builds the neighbour list, computes forces.
  void init(double dt);
  void step();
  void run(long steps, const std::function<bool(const System&)>& every_step = {});
  // Steps until time() is within half a step of t_end (with a fixed step: round((t_end - time()) / dt)
  // steps).
  void run_until(double t_end);

  double time() const { return time_; }
  double dt() const { return dt_; }  // the next step's (adaptive: changes after every step)
  bool adaptive() const { return options.adaptive.cap > 0; }
  // The step to report: the fixed one, or with the adaptive step the mean so far (time / steps).
  double mean_dt() const {
    return adaptive() && stats_.steps > 0 ? time_ / static_cast<double>(stats_.steps) : dt_;
  }
  // The largest speed of approach among the pairs of the last force evaluation (adaptive step only).
  double largest_approach() const { return approach_; }
  const RunStats& stats() const { return stats_; }
  bool conservative() const;  // no dissipative effect: the energy guard is armed
  // Total energy (kinetic + Hertz + vdW + conservative body forces); meaningful for conservative scenes.
  double potential_energy() const;
  double total_energy() const { return particles.kinetic_energy() + potential_energy(); }
  // Checks non-finite values, overlap, wall passage, energy growth; throws StageError with a diagnostic.
  void guard() const;
  // Pairs and sphere-wall pairs with gap <= range (range <= the list's range + skin): fn(i, j, gap), j < 0 =
  // wall -1-j. Also visits each particle against the large bodies.
  void for_each_near(double range, const std::function<void(int, int, double)>& fn) const;
  // Contacts that ended (and, after close_contact_log(), those still open) when the log is enabled.
  const std::vector<ContactRecord>& contact_log() const { return log_; }
  void close_contact_log();
  const std::vector<int>& large_bodies() const { return large_; }
  // The contact histories (listed pairs, large bodies, walls; their springs, JKR roots and live flags) hashed
  // (FNV-1a): two runs that should agree compare their contact state with it
  // (tests/dem/force_lanes_test.cpp).
  std::uint64_t history_checksum() const;
  // Particles embedded in a wall by the pinch rule (they are fixed; for_each_near skips them against large
  // bodies).
  bool embedded(std::size_t i) const { return i < embedded_.size() && embedded_[i] != 0; }
  int embedded_count() const { return n_embedded_; }
  double interaction_range() const { return range_; }
  // The force loop's lane width init() took: 16, 8, 4 or 0 (SystemOptions::lanes, DPIFLOW_LANES and what
  // the CPU has).
  int lane_width() const { return lanes_; }

  // the force loop (force_loop.hpp); public so the dispatch table can take its address
  template <unsigned F>
  void compute_forces();

 private:
  void compute_forces_dispatch();
  void release(ContactHistory& h, ContactLogState* lg, int i, int j);
  void embed(std::size_t i);
  void adapt_step(double v_max);  // v_max: the largest particle speed after this step
  template <unsigned F, bool Wall>
  void interact(int i, int j, const double* n, double gap, double rj, const double* vj, const double* wj,
                double inv_mj, double inv_ij, int mat_j, ContactHistory& h, ContactLogState* lg,
                PairMemo& memo, const LoopConstants& lc, OverlapMax& om);
#if defined(__x86_64__) && defined(__GNUC__)
  // the force loop's lanes (force_lanes.hpp): four (AVX2), eight or sixteen (AVX-512) contacts at a time
  template <unsigned F>
  [[gnu::target("avx2")]] bool carrier_lanes(const int* idx, const CarrierView& cv, PairMemo& memo,
                                             const LoopConstants& lc, OverlapMax& om,
                                             std::integral_constant<int, 4>);
  template <unsigned F>
  [[gnu::target("avx512f,avx512dq")]] bool carrier_lanes(const int* idx, const CarrierView& cv,
                                                         PairMemo& memo, const LoopConstants& lc,
                                                         OverlapMax& om, std::integral_constant<int, 8>);
  template <unsigned F>
  [[gnu::target("avx2")]] int pair_lanes(const int* near, PairMemo& memo, PairMemo& memo_b,
                                         const LoopConstants& lc, OverlapMax& om, bool any_embedded,
                                         int& scalar_next, std::integral_constant<int, 4>);
  template <unsigned F>
  [[gnu::target("avx512f,avx512dq")]] int pair_lanes(const int* near, PairMemo& memo, PairMemo& memo_b,
                                                     const LoopConstants& lc, OverlapMax& om,
                                                     bool any_embedded, int& scalar_next,
                                                     std::integral_constant<int, 8>);
  template <unsigned F>
  [[gnu::target("avx512f,avx512dq")]] bool carrier_lanes(const int* idx, const CarrierView& cv,
                                                         PairMemo& memo, const LoopConstants& lc,
                                                         OverlapMax& om, std::integral_constant<int, 16>);
  template <unsigned F>
  [[gnu::target("avx512f,avx512dq")]] int pair_lanes(const int* near, PairMemo& memo, PairMemo& memo_b,
                                                     const LoopConstants& lc, OverlapMax& om,
                                                     bool any_embedded, int& scalar_next,
                                                     std::integral_constant<int, 16>);
#endif

  std::vector<WallEntry> walls_;
  std::vector<std::string> effect_names_;
  unsigned flags_ = 0;
  bool log_contacts_ = false;
  std::vector<std::unique_ptr<BodyForce>> body_;
  std::vector<int> small_, large_;
  NeighborList list_;
  std::vector<std::vector<ContactHistory>> large_hist_, wall_hist_;
  // large_near_[l][i] = 1: particle i was in range of large body l at the last force evaluation (or may
  // be: the carrier loop's range pass checks the histories of those only)
  std::vector<std::vector<std::uint8_t>> large_near_;
  std::vector<std::vector<std::uint8_t>> wall_near_;  // the same for the plane walls (range_lanes.hpp)
  std::vector<std::vector<ContactLogState>> large_log_, wall_log_;  // with the contact log only
  std::vector<ContactRecord> log_;
  std::vector<int> near_;  // force loop scratch: listed pairs within range this step
  std::vector<int> gone_;  // force loop scratch: listed pairs that left the range this step (range_lanes.hpp)
  // pinch state: backed_[i] = i touched a wall (last step) or an embedded particle (this step)
  std::vector<std::uint8_t> embedded_, backed_;
  std::vector<int> to_embed_;
  int n_embedded_ = 0;
  bool pinch_on_ = false;
  int lanes_ = 0;  // the force loop's lane width: 16, 8, 4 or 0 (options.lanes and what the CPU has)
  void (System::*force_fn_)() = nullptr;
  double time_ = 0, dt_ = 0, range_ = 0, global_damping_ = 0;
  double approach_ = 0;  // adaptive step: the force loop's largest approach speed, m/s
  RunStats stats_;
  // guard state, updated by the force loop
  double max_overlap_ratio_ = 0;
  int overlap_i_ = -1, overlap_j_ = 0;
  int through_wall_ = -1, through_wall_id_ = 0;
  double energy0_ = 0;
  mutable double energy_scale_ = 0;
  bool initialised_ = false;
};

}  // namespace dpiflow::dem
