// One impact of a coated carrier on a wall: docs/physics-stage1.md section 5 steps 3-8.
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Geometry>

#include "stages/dem/analysis/classify.hpp"
#include "stages/dem/flow/simple_flows.hpp"
#include "stages/dem/geometry/plane_wall.hpp"
#include "stages/dem/system.hpp"
#include "stages/dem/timestep.hpp"
#include "stages/impact/impact_model.hpp"

namespace dpiflow::impact {
namespace {

// A uniformly random rotation from the orientation index (Shoemake 1992, uniform random unit quaternion).
Eigen::Matrix3d random_rotation(int orientation) {
  std::mt19937_64 rng(0x51ed270b27e5c3a1ULL +
                      static_cast<std::uint64_t>(orientation) * 0x9e3779b97f4a7c15ULL);
  std::uniform_real_distribution<double> u(0, 1);
  const double u1 = u(rng), u2 = u(rng), u3 = u(rng);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  Eigen::Quaterniond q(b * std::cos(2 * std::numbers::pi * u3), a * std::sin(2 * std::numbers::pi * u2),
                       a * std::cos(2 * std::numbers::pi * u2), b * std::sin(2 * std::numbers::pi * u3));
  return q.normalized().toRotationMatrix();
}

}  // namespace

ImpactOutcome run_impact(const ImpactConfig& cfg, const CoatedState& coated, StageContext* ctx) {
  ImpactOutcome out;
  const auto& cc = cfg.coating;
  dem::System s;
  const int mc = s.materials.add(to_material(cc.carrier, "carrier"));
  const int md = s.materials.add(to_material(cc.drug, "drug"));
  const int mw = s.materials.add(to_material(cfg.wall, "wall"));
  s.options.h_min = cc.h_min;
  s.options.h_cut = cc.h_cut;
  s.options.overlap_limit = cfg.overlap_limit;
  s.options.pinch_overlap = cfg.pinch_overlap;
  s.options.body.gravity = Vec3(0, 0, -9.81);
  if (cfg.flow == "linear_shear")
    s.options.body.flow = std::make_shared<dem::LinearShearFlow>(Vec3(cfg.shear_velocity, 0, 0), Vec3::Zero(),
                                                                 Vec3::UnitZ(), cfg.shear_layer);
  else
    s.options.body.flow = std::make_shared<dem::UniformFlow>(Vec3(cfg.shear_velocity, 0, 0));
  s.options.body.drag_model = cfg.drag_model;
  s.options.body.cunningham = cfg.cunningham;
  try {
    s.set_effects(cfg.effects);
  } catch (const std::invalid_argument& e) {
    throw StageError(std::string("impact: effects: ") + e.what());
  }
  // orientation, launch position and velocity
  const Eigen::Matrix3d rot = random_rotation(cfg.orientation);
  std::vector<Vec3> rel;
  rel.reserve(coated.drugs.size());
  double lowest = -coated.carrier_radius;
  for (const auto& x : coated.drugs) {
    rel.push_back(rot * x);
    lowest = std::min(lowest, rel.back().z() - coated.drug_radius);
  }
  const double gap = cfg.launch_gap >= 0 ? cfg.launch_gap : cc.drug.diameter;
  const Vec3 centre(0, 0, gap - lowest);
  const Vec3 v0(cfg.velocity * std::cos(cfg.angle), 0, -cfg.velocity * std::sin(cfg.angle));
  s.particles.add(centre, cc.carrier.diameter, cc.carrier.density, mc, v0);
  std::vector<int> drugs;
  for (const auto& x : rel)
    drugs.push_back(static_cast<int>(s.particles.add(centre + x, cc.drug.diameter, cc.drug.density, md, v0)));
  s.add_wall(std::make_shared<dem::PlaneWall>(Vec3::Zero(), Vec3::UnitZ()), mw, "wall");
  const auto ts = dem::choose_time_step(s, cfg.velocity, cfg.dt_factor, cfg.dt_fixed);
  out.warnings = ts.warnings;
  const bool adaptive = cfg.dt_rule == "adaptive" && cfg.dt_fixed <= 0;
  if (adaptive) s.options.adaptive = dem::adaptive_step(ts, cfg.dt_factor);
  s.init(ts.dt);  // adaptive: the launch step (at the impact speed) is the first
  out.drug_count = static_cast<int>(drugs.size());

  dem::Classifier classifier(0, drugs, cfg.h_link, cfg.link_hysteresis);
  // classification every sample_interval (a whole number of steps when the step is fixed), up to max_time
  const long sample_steps = std::max(1L, std::lround(cfg.sample_interval / ts.dt));
  const double interval = adaptive ? cfg.sample_interval : static_cast<double>(sample_steps) * ts.dt;
  const double t_cap = adaptive ? cfg.max_time : std::ceil(cfg.max_time / ts.dt) * ts.dt;
  const double n = std::max(1, out.drug_count);
  dem::Classification c = classifier.classify(s);
  std::vector<dem::DrugClass> prev = c.cls;
  out.series.push_back({0.0, c.n_residue / n, c.n_deposited / n, c.n_airborne / n});
  double last_change = -1;
  out.end_reason = "max_time";
  for (long k = 1; s.time() < t_cap - 0.5 * s.dt(); ++k) {
    s.run_until(std::min(static_cast<double>(k) * interval, t_cap));
    if (ctx && ctx->cancelled()) throw StageError("impact: cancelled");
    const double t = s.time();
    if (out.first_contact < 0) {
      for (std::size_t i = 0; i < s.particles.size(); ++i)
        if (s.particles.x[i].z() - s.particles.radius[i] <= 0) {
          out.first_contact = t;
          break;
        }
    }
    c = classifier.classify(s);
    if (c.cls != prev) last_change = t;
    prev = c.cls;
    out.series.push_back({t, c.n_residue / n, c.n_deposited / n, c.n_airborne / n});
    if (out.first_contact >= 0 && t - std::max(out.first_contact, last_change) >= cfg.end_window - 1e-15) {
      out.end_reason = "stable";
      break;
    }
    if (ctx) ctx->progress(std::min(1.0, t / cfg.max_time), "impact");
  }
  if (out.end_reason == "max_time")
    out.warnings.push_back(
        "impact: fractions still changing at the time cap max_time; the result is the state then");
  s.guard();
  out.end_time = s.time();
  out.steps = s.stats().steps;
  out.dt = s.mean_dt();
  out.dt_min = s.stats().dt_min;
  out.dt_max = s.stats().dt_max;
  out.particle_steps = s.stats().particle_steps;
  out.rebuilds = s.stats().rebuilds;
  out.embedded = s.embedded_count();
  out.rpf = c.n_residue / n;
  out.dpf = c.n_deposited / n;
  out.af = c.n_airborne / n;
  int fine = 0;
  const double d = cc.drug.diameter;
  for (const auto& f : c.fragments) {
    Fragment fr;
    fr.n = static_cast<int>(f.size());
    fr.d_v = d * std::cbrt(static_cast<double>(fr.n));
    fr.d_a = fr.d_v * std::sqrt(cc.drug.density / 1000.0);  // chi = 1, rho_0 = 1000 kg/m^3
    fr.fine_dv = fr.d_v < cfg.fine_size;
    fr.fine_da = fr.d_a < cfg.fine_size;
    if (cfg.fine_basis == "d_a" ? fr.fine_da : fr.fine_dv) fine += fr.n;
    out.fragments.push_back(fr);
  }
  out.fpf_loaded = fine / n;
  out.fpf_aerosol = c.n_airborne > 0 ? static_cast<double>(fine) / c.n_airborne : 0.0;
  return out;
}

}  // namespace dpiflow::impact
