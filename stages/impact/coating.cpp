// Coating by centripetal compaction (Yang, Yu, Choi, Coates & Chan 2008, Powder Technol 184:122), then
// relaxation: docs/physics-stage1.md section 5 step 2.
#include <cmath>
#include <numbers>
#include <random>
#include <unordered_map>

#include "stages/dem/effects/vdw.hpp"
#include "stages/dem/system.hpp"
#include "stages/dem/timestep.hpp"
#include "stages/impact/impact_model.hpp"

namespace dpiflow::impact {
namespace {

// f = -F x/|x| on every free particle, towards the origin (the fixed carrier's centre).
class CentripetalPull : public dem::BodyForce {
 public:
  explicit CentripetalPull(double f) : f_(f) {}
  void apply(dem::Particles& p, double) override {
    if (!on) return;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.fixed[i]) continue;
      const double r = p.x[i].norm();
      if (r > 0) p.f[i] -= f_ / r * p.x[i];
    }
  }
  bool on = true;

 private:
  double f_;
};

double max_speed(const dem::Particles& p) {
  double v2 = 0;
  for (std::size_t i = 0; i < p.size(); ++i) v2 = std::max(v2, p.v[i].squaredNorm());
  return std::sqrt(v2);
}

}  // namespace

dem::Material to_material(const Body& b, const std::string& name) {
  dem::Material m;
  m.name = name;
  m.density = b.density;
  m.youngs = b.youngs;
  m.poisson = b.poisson;
  m.hamaker = b.hamaker;
  m.friction = b.friction;
  m.rolling = b.rolling;
  m.damping_n = m.damping_t = b.damping;
  m.surface_energy = b.surface_energy;
  return m;
}

int default_drug_count(double carrier_diameter, double drug_diameter) {
  const double q = carrier_diameter / drug_diameter;
  return static_cast<int>(std::lround(q * q * q / 62.5));
}

Json CoatedState::to_json() const {
  Json j;
  j["carrier_radius"] = carrier_radius;
  j["drug_radius"] = drug_radius;
  Json arr = Json::array();
  for (const auto& x : drugs) arr.push_back({x.x(), x.y(), x.z()});
  j["particles"] = std::move(arr);
  j["relaxation_time_s"] = time;
  j["steps"] = steps;
  j["max_speed_m_s"] = max_speed;
  j["coverage"] = coverage;
  j["drug_count"] = drugs.size();
  j["settled"] = settled;
  return j;
}

CoatedState CoatedState::from_json(const Json& j) {
  CoatedState c;
  c.carrier_radius = j.at("carrier_radius").get<double>();
  c.drug_radius = j.at("drug_radius").get<double>();
  for (const auto& p : j.at("particles"))
    c.drugs.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  c.time = j.value("relaxation_time_s", 0.0);
  c.steps = j.value("steps", 0L);
  c.coverage = j.value("coverage", 0.0);
  return c;
}

CoatedState coat(const CoatingConfig& cfg, StageContext* ctx) {
  const double rc = 0.5 * cfg.carrier.diameter, rd = 0.5 * cfg.drug.diameter;
  const int n = cfg.drug_count;
  if (n < 1) throw StageError("coating: drug_count must be at least 1");
  // the shell R_c + r < |x| < R_out with a volume shell_factor x the total drug volume
  const double r_in = rc + rd + 1e-9;
  const double r_out = std::cbrt(r_in * r_in * r_in + cfg.shell_factor * n * rd * rd * rd);
  std::mt19937_64 rng(0x9e3779b97f4a7c15ULL ^ static_cast<std::uint64_t>(cfg.seed));
  std::uniform_real_distribution<double> u01(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  std::vector<Vec3> pos;
  std::unordered_map<long long, std::vector<int>> grid;
  const double cell = 2 * rd + 1e-9;
  auto cell_key = [&](long long x, long long y, long long z) { return (x * 1000003LL + y) * 1000033LL + z; };
  long attempts = 0;
  while (static_cast<int>(pos.size()) < n) {
    if (++attempts > 1000L * n + 100000)
      throw StageError("coating: could not place " + std::to_string(n) +
                       " drug particles without overlap in the shell; "
                       "raise coating.shell_factor");
    Vec3 dir(gauss(rng), gauss(rng), gauss(rng));
    if (dir.squaredNorm() < 1e-12) continue;
    dir.normalize();
    const double r = std::cbrt(r_in * r_in * r_in + u01(rng) * (r_out * r_out * r_out - r_in * r_in * r_in));
    const Vec3 x = r * dir;
    const long long cx = static_cast<long long>(std::floor(x.x() / cell)),
                    cy = static_cast<long long>(std::floor(x.y() / cell)),
                    cz = static_cast<long long>(std::floor(x.z() / cell));
    bool ok = true;
    for (int a = -1; a <= 1 && ok; ++a)
      for (int b = -1; b <= 1 && ok; ++b)
        for (int c = -1; c <= 1 && ok; ++c) {
          auto it = grid.find(cell_key(cx + a, cy + b, cz + c));
          if (it == grid.end()) continue;
          for (int k : it->second)
            if ((pos[static_cast<std::size_t>(k)] - x).squaredNorm() < cell * cell) ok = false;
        }
    if (!ok) continue;
    grid[cell_key(cx, cy, cz)].push_back(static_cast<int>(pos.size()));
    pos.push_back(x);
  }

  dem::System s;
  const int mc = s.materials.add(to_material(cfg.carrier, "carrier"));
  const int md = s.materials.add(to_material(cfg.drug, "drug"));
  s.options.h_min = cfg.h_min;
  s.options.h_cut = cfg.h_cut;
  s.particles.add(Vec3::Zero(), cfg.carrier.diameter, cfg.carrier.density, mc, Vec3::Zero(), Vec3::Zero(),
                  true);
  for (const auto& x : pos) s.particles.add(x, cfg.drug.diameter, cfg.drug.density, md);
  if (cfg.adhesion == "jkr")
    s.set_effects({"jkr", "damping", "mindlin", "rolling"});
  else
    s.set_effects({"hertz", "damping", "mindlin", "rolling", "vdw"});
  s.materials.finalize();
  const double f_vdw = dem::effects::vdw_sphere_sphere(s.materials.pair(mc, md).hamaker, rd, rc, cfg.h_min);
  double pull_force = cfg.force_fraction * f_vdw;
  if (!(pull_force > 0)) pull_force = cfg.force_fraction * 1e-8;  // zero Hamaker constant: a nominal pull
  auto pull = std::make_unique<CentripetalPull>(pull_force);
  CentripetalPull* pull_ptr = pull.get();
  s.add_body_force(std::move(pull));
  s.set_global_damping(cfg.damping_rate);
  const auto ts = dem::choose_time_step(s, 1.0, cfg.dt_factor);
  s.init(ts.dt);
  CoatedState out;
  out.settled = true;
  const long chunk = std::max(1L, static_cast<long>(0.5e-6 / ts.dt));
  auto phase = [&](double speed, double progress0) {
    const double t0 = s.time();
    while (true) {
      s.run(chunk);
      if (ctx && ctx->cancelled()) throw StageError("coating: cancelled");
      const double t = s.time() - t0;
      if (t > 1e-6 && max_speed(s.particles) < speed) return true;
      if (t >= cfg.max_time) return false;
      if (ctx) ctx->progress(progress0 + 0.5 * t / cfg.max_time, "coating");
    }
  };
  if (!phase(cfg.settle_speed, 0.0)) out.settled = false;
  pull_ptr->on = false;
  if (!phase(cfg.relax_speed, 0.5)) out.settled = false;
  out.carrier_radius = rc;
  out.drug_radius = rd;
  out.time = s.time();
  out.steps = s.stats().steps;
  out.max_speed = max_speed(s.particles);
  for (std::size_t i = 1; i < s.particles.size(); ++i) out.drugs.push_back(s.particles.x[i]);
  out.coverage = n * rd * rd / (4 * (rc + rd) * (rc + rd));
  return out;
}

}  // namespace dpiflow::impact
