// Stage I procedure (docs/physics-stage1.md section 5): coating by centripetal compaction and relaxation,
// then one impact of the coated carrier on a wall, classified into residue / deposited / airborne fragments.
// Pure functions of their configuration (seeded explicitly).
#pragma once
#include <string>
#include <vector>

#include "engine/core/json.hpp"
#include "engine/core/stage.hpp"
#include "stages/dem/material.hpp"
#include "stages/dem/particles.hpp"

namespace dpiflow::impact {

using dem::Vec3;

struct Body {
  double diameter = 0, density = 0, hamaker = 0, youngs = 0, poisson = 0.3, friction = 0.3, rolling = 0.01,
         damping = 0.3, surface_energy = 0;
};

struct CoatingConfig {
  Body carrier, drug;
  int drug_count = 0;
  int seed = 1;
  double shell_factor = 10;                        // shell volume / total drug volume [choice]
  double force_fraction = 0.05;                    // m_d g_c / F_vdw,drug-carrier(h_min) [choice]
  double damping_rate = 1e6;                       // global velocity damping during coating, 1/s [choice]
  double settle_speed = 1e-3, relax_speed = 1e-4;  // m/s [spec]
  double max_time = 200e-6;                        // cap of each phase, s
  double h_min = 0.4e-9, h_cut = 100e-9;
  std::string adhesion = "vdw";  // vdw | jkr
  double dt_factor = 0.1;
};

struct CoatedState {
  double carrier_radius = 0, drug_radius = 0;
  std::vector<Vec3> drugs;  // centres relative to the carrier centre
  double time = 0;          // simulated coating + relaxation time, s
  long steps = 0;
  double max_speed = 0;  // at the end
  double coverage = 0;   // projected drug area / carrier surface
  bool settled = true;
  Json to_json() const;
  static CoatedState from_json(const Json& j);
};

struct ImpactConfig {
  CoatingConfig coating;
  Body wall;
  double velocity = 15, angle = 0.7853981633974483;  // m/s, rad from the wall plane
  int orientation = 0;
  double shear_velocity = 20;
  std::string flow = "linear_shear";  // linear_shear | uniform (docs/impact.md, "Stage I air flow")
  double shear_layer = 1e-3;
  std::vector<std::string> effects;
  std::string drag_model = "di_felice";
  bool cunningham = false;
  double dt_factor = 0.1, dt_fixed = 0;
  std::string dt_rule = "adaptive";  // adaptive | launch (docs/impact.md, "Time step")
  double end_window = 0.1e-3, max_time = 2e-3, sample_interval = 1e-6;
  double h_link = 0.4e-9, link_hysteresis = 1e-9;
  double fine_size = 5e-6;
  std::string fine_basis = "d_v";  // d_v | d_a
  double launch_gap = -1;          // lowest surface above the wall, m; < 0: one drug diameter
  double overlap_limit = 0.5;
  double pinch_overlap = 0.2;  // dem::SystemOptions::pinch_overlap [choice]
};

struct Fragment {
  int n = 0;
  double d_v = 0, d_a = 0;
  bool fine_dv = false, fine_da = false;
};

struct SeriesPoint {
  double t, rpf, dpf, af;
};

struct ImpactOutcome {
  int drug_count = 0;
  double rpf = 0, dpf = 0, af = 0, fpf_aerosol = 0, fpf_loaded = 0;
  std::vector<Fragment> fragments;
  std::vector<SeriesPoint> series;
  double dt = 0, end_time = 0, first_contact = -1;  // dt: the step (adaptive: the mean, end_time / steps)
  double dt_min = 0, dt_max = 0;                    // the smallest and largest step taken
  long steps = 0;
  double particle_steps = 0;
  long rebuilds = 0;
  int embedded = 0;  // drugs pressed into the wall by the pinch rule (counted in dpf)
  std::string end_reason;
  std::vector<std::string> warnings;
};

// N_d = (D/d)^3 / 62.5 (the seed's volume ratio), rounded.
int default_drug_count(double carrier_diameter, double drug_diameter);

CoatedState coat(const CoatingConfig& cfg, StageContext* ctx = nullptr);
ImpactOutcome run_impact(const ImpactConfig& cfg, const CoatedState& coated, StageContext* ctx = nullptr);

// Parameters <-> configurations (canonical params, SI).
ImpactConfig impact_config(const Json& params);
CoatingConfig coating_config(const Json& params);
Json coating_params_from_impact(const Json& impact_params);  // Prerequisite::derive

// The same materials as a DEM material (E replaced by the reduced modulus when asked).
dem::Material to_material(const Body& b, const std::string& name);

}  // namespace dpiflow::impact
