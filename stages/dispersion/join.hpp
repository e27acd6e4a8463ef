// The join of paper Eq. 6: walk each carrier's collision history through the stage I fractions.
//
// For a carrier with drug R_1 = 1 (fraction of its own load) the k-th counted collision at (v_k, theta_k)
// releases
//   fine   R_k * FPF_loaded(v_k, theta_k)
//   coarse R_k * (AF(v_k, theta_k) - FPF_loaded(v_k, theta_k))
//   wall   R_k * DPF_loaded(v_k, theta_k)            (deposited on the device wall)
// and leaves R_{k+1} = R_k * RPF_loaded(v_k, theta_k) on the carrier. What is left after the last collision
// is on the carrier when it exits (emitted, not fine) or when the run ends with it still in the device
// (retained). Nothing here knows where the fractions come from: the stage binds them to
// stages/surface/surface_eval.hpp.
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "stages/surface/surface_eval.hpp"

namespace dpiflow::dispersion {

using surface::Fractions;

struct Collision {
  double t_s = 0;
  std::int64_t k = 0;    // index in the carrier's history (tie-break for equal times)
  bool wall = true;      // false: carrier-carrier
  double v_m_s = 0;      // impact velocity
  double theta_deg = 0;  // impact angle from the wall plane, 90 = normal
};

struct CarrierHistory {
  std::int64_t id = 0;
  double diameter_m = 0;
  bool retained = false;              // still in the device when the inhaler run ended
  std::vector<Collision> collisions;  // any order: walk() sorts by (t_s, k)
};

// The fractions of one collision; `diameter_m` selects (or interpolates between) the surfaces.
using FractionFn = std::function<Fractions(double v_m_s, double theta_deg, double diameter_m)>;

struct JoinOptions {
  bool count_carrier_collisions = false;  // the paper counts carrier-wall impacts only
  double load_exponent = 3.0;             // drug load of a carrier ~ D^load_exponent (N_d ~ D^3)
};

// One carrier's balance, as fractions of its own load: fine + coarse + deposited + remaining = 1.
struct CarrierBalance {
  std::int64_t id = 0;
  double diameter_m = 0;
  double weight = 1;  // relative drug load, (D/um)^load_exponent (only ratios matter)
  bool exited = true;
  std::int64_t n_impacts = 0;  // collisions evaluated (wall only unless count_carrier_collisions)
  std::int64_t n_out_of_domain = 0;
  std::int64_t n_below_threshold = 0;
  std::int64_t n_guarded = 0;  // fractions the join's guard had to repair (should stay 0 with SurfaceSet)
  double fine = 0, coarse = 0, deposited = 0, remaining = 1;
};

// The join's own guard: every fraction finite and in [0, 1], fpf <= aerosol, aerosol + rpf + dpf = 1 (rpf is
// recomputed as 1 - aerosol - dpf so that every collision conserves mass to rounding). Throws StageError on a
// non-finite value. `*adjusted` is set if a value had to move by more than 1e-9.
Fractions guard_fractions(const Fractions& f, bool* adjusted);

CarrierBalance walk_carrier(const CarrierHistory& carrier, const FractionFn& fractions,
                            const JoinOptions& options);

// Load-weighted means over carriers (the fractions are of the total loaded drug).
struct Summary {
  std::int64_t n_carriers = 0, n_exited = 0, n_retained = 0;
  std::int64_t n_collisions = 0, n_out_of_domain = 0, n_below_threshold = 0, n_guarded = 0;
  double fpf_loaded = 0;              // fine / loaded
  double coarse_aerosol = 0;          // coarse airborne / loaded
  double device_deposition = 0;       // on the device wall / loaded
  double on_carriers_exit = 0;        // still on carriers that left the device / loaded
  double on_carriers_retained = 0;    // on carriers retained in the device / loaded
  double emitted = 0;                 // loaded - device deposition - on retained carriers
  std::optional<double> fpf_emitted;  // fine / emitted (none if nothing is emitted)
};

// Means over `carriers`, or over the resample carriers[sample[i]] if `sample` is given.
Summary summarize(const std::vector<CarrierBalance>& carriers,
                  const std::vector<std::size_t>* sample = nullptr);

}  // namespace dpiflow::dispersion
