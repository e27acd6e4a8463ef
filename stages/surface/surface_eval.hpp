// Evaluating a stored set of response surfaces (the result of one `surface` task) at an impact (v, theta).
// THE CONTRACT between the surface stage and the dispersion stage: dispersion evaluates surfaces only through
// this.
//
// The surface result JSON (written by the surface stage, read by from_json):
// {
//   "carrier_diameter": 1e-4,                       // m
//   "variables": {"v": "velocity_m_s", "theta": "angle_deg"},
//   "surfaces": {                                  // one per response
//     "fpf_loaded": {"model": "a + b*v + c*theta + d*v^2 + e*theta^2",
//                    "coefficients": {"a": 0.1, ...},      // in the user's units (v in m/s, theta in deg)
//                    "domain": {"v": [5, 20], "theta": [15, 90]}, ...diagnostics...},
//     "rpf_loaded": {...}, "dpf_loaded": {...}, "aerosol_fraction": {...}
//   },
//   "threshold_velocity": 0.0,                      // m/s: impacts slower than this release nothing
//   "out_of_domain": "clamp"                        // or "refuse"
// }
// The stage also writes (additive, not read by from_json): "threshold_method", "threshold_note",
// "release_level", "consistency" (how far the raw fits are from consistent), "n_points"; each surface carries
// its diagnostics (std_errors, r2, adj_r2, rmse, cv_rmse, cond, solver, ceres_agreement, ...:
// docs/surfaces.md). Between the threshold and the lowest fitted velocity, release ramps linearly
// (docs/surfaces.md).
#pragma once
#include <memory>
#include <string>

#include "engine/core/json.hpp"

namespace dpiflow::surface {

struct Fractions {
  double fpf_loaded = 0;         // fine drug released by this impact / drug on the carrier before it
  double rpf_loaded = 1;         // drug left on the carrier
  double dpf_loaded = 0;         // drug deposited on the wall
  double aerosol_fraction = 0;   // airborne drug (fine + coarse)
  bool outside_domain = false;   // (v, theta) was outside the fitted domain (clamped to its edge)
  bool below_threshold = false;  // v below the threshold velocity: nothing released (rpf = 1)
};

class SurfaceSet {
 public:
  // Throws dpiflow::StageError if the document is malformed or a model cannot be parsed.
  static SurfaceSet from_json(const Json& surface_result);
  // Always consistent: aerosol + rpf + dpf = 1, 0 <= fpf <= aerosol, every value in [0, 1] and finite.
  // With out_of_domain = "refuse", a point outside the domain throws dpiflow::StageError.
  Fractions eval(double v_m_s, double theta_deg) const;
  double carrier_diameter() const;  // m

  // Added by the surface stage's owner: the fitted surfaces at (v, theta) as they are, before the threshold,
  // the clamp and the consistency projection (may be inconsistent; used to report how far the fits are from
  // it).
  Fractions eval_raw(double v_m_s, double theta_deg) const;
  double threshold_velocity() const;  // m/s
  // The fitted domain of v (m/s) and theta (deg), the intersection over the four surfaces.
  double v_min() const;
  double v_max() const;
  double theta_min() const;
  double theta_max() const;

  struct Impl;
  SurfaceSet();
  ~SurfaceSet();
  SurfaceSet(SurfaceSet&&) noexcept;
  SurfaceSet& operator=(SurfaceSet&&) noexcept;
  SurfaceSet(const SurfaceSet&);

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace dpiflow::surface
