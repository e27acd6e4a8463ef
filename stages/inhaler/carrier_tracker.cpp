#include "stages/inhaler/carrier_tracker.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "stages/dem/geometry/cylinder_wall.hpp"
#include "stages/dem/geometry/disk_wall.hpp"
#include "stages/inhaler/carrier_forces.hpp"

namespace dpiflow::inhaler {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxContacts = 3;

double kinetic(const CarrierState& c, const Eigen::Vector3d& g) {
  return 0.5 * c.m * g.squaredNorm() + 0.5 * c.I * c.w.squaredNorm();
}
}  // namespace

// Contact set stored compactly in CarrierState::contact_surface (bit mask of surface indices).
static bool in_contact(const CarrierState& c, int s) {
  return c.contact_surface >= 0 && (c.contact_surface >> s) & 1;
}

CarrierTracker::CarrierTracker(const InhalerConfig& cfg, const dem::FlowField& flow)
    : cfg_(cfg),
      flow_(flow),
      dev_(cfg.geometry,
           dem::capsule_omega(dem::flow_rate_from_inlet_velocity(cfg.geometry, cfg.inlet_velocity))),
      rng_(cfg.seed) {
  wall_speed_max_ = std::abs(dev_.capsule().omega()) * dev_.capsule().half_length();
  const double ec = (1 - cfg.poisson * cfg.poisson) / cfg.youngs_modulus;
  const double ew = (1 - cfg.wall_poisson * cfg.wall_poisson) / cfg.wall_youngs_modulus;
  e_star_wall_ = 1.0 / (ec + ew);
  e_star_pair_ = 1.0 / (2 * ec);
  for (const auto& sp : dev_.surfaces()) {
    SurfaceKind k;
    if (auto* d = dynamic_cast<const dem::DiskWall*>(sp.get())) {
      k.kind = 1;
      k.z0 = d->z0();
      k.side = d->side();
    } else if (auto* cy = dynamic_cast<const dem::CylinderWall*>(sp.get())) {
      k.kind = 2;
      k.R = cy->radius();
      k.z0 = cy->z0();
      k.z1 = cy->z1();
    }
    kinds_.push_back(k);
  }
}

// A chord x0 -> x1 cannot touch surface s if (disk) both ends are on the fluid side of its plane by more than
// r (the signed plane distance is linear along the chord), or (cylinder, inside) both ends lie within its z
// range with non-negative gaps (R - rho is concave along a chord, so it cannot dip below its end values).
bool CarrierTracker::chord_clear(int s, const Eigen::Vector3d& x0, const Eigen::Vector3d& x1,
                                 double r) const {
  const auto& k = kinds_[s];
  if (k.kind == 1) return k.side * (x0.z() - k.z0) >= r && k.side * (x1.z() - k.z0) >= r;
  if (k.kind == 2) {
    if (x0.z() < k.z0 || x0.z() > k.z1 || x1.z() < k.z0 || x1.z() > k.z1) return false;
    const double r0 = std::sqrt(x0.x() * x0.x() + x0.y() * x0.y()),
                 r1 = std::sqrt(x1.x() * x1.x() + x1.y() * x1.y());
    return k.R - r0 - r >= 0 && k.R - r1 - r >= 0;
  }
  return false;
}

void CarrierTracker::add_carrier(const Eigen::Vector3d& x, const Eigen::Vector3d& v, double d,
                                 double t_inject) {
  CarrierState c;
  c.x = c.x_sync = x;
  c.v = v;
  c.d = d;
  c.r = 0.5 * d;
  c.m = cfg_.density * kPi / 6.0 * d * d * d;
  c.I = 0.4 * c.m * c.r * c.r;
  c.t_inject = t_inject;
  c.contact_surface = 0;  // empty mask
  c_.push_back(c);
  CarrierRecord rec;
  rec.id = static_cast<int>(c_.size()) - 1;
  rec.diameter = d;
  rec.t_inject = t_inject;
  log_.carriers.push_back(rec);
}

void CarrierTracker::inject_from_capsule() {
  const auto& cap = dev_.capsule();
  const double t_empty = emptying_time(cfg_);
  for (int i = 0; i < cfg_.count; ++i) {
    double d = cfg_.diameter;
    if (cfg_.distribution == SizeDistribution::Uniform) {
      d = cfg_.diameter_min + (cfg_.diameter_max - cfg_.diameter_min) * rng_.uniform();
    } else if (cfg_.distribution == SizeDistribution::LogNormal) {
      for (int k = 0; k < 1000; ++k) {
        d = cfg_.diameter * std::exp(std::log(cfg_.sigma_g) * rng_.normal());
        if (d >= cfg_.diameter_min && d <= cfg_.diameter_max) break;
      }
      d = std::clamp(d, cfg_.diameter_min, cfg_.diameter_max);
    }
    const double ti = cfg_.count > 0 ? t_empty * i / cfg_.count : 0.0;
    const int end = (i % 2 == 0) ? 1 : -1;
    const Eigen::Vector3d ax = cap.axis(ti);
    const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(ax);
    const double a = 0.3 * cap.radius();
    const double o1 = a * (2 * rng_.uniform() - 1), o2 = a * (2 * rng_.uniform() - 1);
    const Eigen::Vector3d x =
        cap.tip(end, ti) + end * (0.5 * d + 1e-6) * ax + o1 * Eigen::Vector3d::UnitZ() + o2 * side;
    const Eigen::Vector3d v = Eigen::Vector3d(-cap.omega() * x.y(), cap.omega() * x.x(), 0) +
                              end * cfg_.injection_radial_velocity * ax;
    if (dev_.min_gap(x, 0.5 * d, ti) < 0)
      throw std::invalid_argument("a carrier of " + std::to_string(d * 1e6) +
                                  " um does not fit between the capsule end and the chamber wall");
    add_carrier(x, v, d, ti);
    c_.back().end = end;
  }
}

void CarrierTracker::free_flight(const CarrierState& c, const dem::FlowSample& /*f*/,
                                 const Eigen::Vector3d& ueff, const Eigen::Vector3d& ab, double tau,
                                 double dt, Eigen::Vector3d& x1, Eigen::Vector3d& v1) const {
  if (!std::isfinite(tau)) {
    v1 = c.v + ab * dt;
    x1 = c.x + c.v * dt + 0.5 * ab * dt * dt;
    return;
  }
  const double E = std::exp(-dt / tau);
  const double om = -std::expm1(-dt / tau);      // 1 - E
  const Eigen::Vector3d term = ueff + ab * tau;  // terminal velocity
  v1 = term + (c.v - term) * E;
  x1 = c.x + term * dt + (c.v - term) * tau * om;
}

void CarrierTracker::impulse(CarrierState& c, const Eigen::Vector3d& n, const Eigen::Vector3d& wv, double e,
                             double mu) {
  const Eigen::Vector3d g = c.v - wv;
  const double gn = g.dot(n);
  if (gn >= 0) return;
  const double Jn = -(1 + e) * c.m * gn;
  const Eigen::Vector3d s = g - gn * n - c.r * c.w.cross(n);
  const double sn = s.norm();
  Eigen::Vector3d dv = (Jn / c.m) * n;
  if (sn > 1e-14) {
    const Eigen::Vector3d th = s / sn;
    const double Jt = std::min(2.0 / 7.0 * c.m * sn, mu * Jn);
    dv -= (Jt / c.m) * th;
    c.w += (c.r * Jt / c.I) * n.cross(th);
  }
  c.v += dv;
}

void CarrierTracker::log_wall_impact(int id, const dem::WallContact& wc, const Eigen::Vector3d& g, double t) {
  const auto& c = c_[id];
  ImpactEvent ev;
  ev.carrier = id;
  ev.t = t;
  ev.with_carrier = false;
  ev.region = dev_.refine_region(wc.region, wc.point);
  ev.partner_id = ev.region;
  ev.x = wc.point.x(), ev.y = wc.point.y(), ev.z = wc.point.z();
  const double gn = g.dot(wc.normal);
  ev.vn = -gn;
  ev.vt = (g - gn * wc.normal).norm();
  ev.v = g.norm();
  ev.angle_deg = ev.v > 0 ? std::asin(std::min(1.0, ev.vn / ev.v)) * 180.0 / kPi : 90.0;
  ev.energy = 0.5 * c.m * ev.v * ev.v;
  ev.energy_normal = 0.5 * c.m * ev.vn * ev.vn;
  ev.diameter = c.d;
  log_.impacts.push_back(ev);
}

void CarrierTracker::begin_contact(int id, int s, const dem::WallContact& wc, double t) {
  auto& c = c_[id];
  const int mask = c.contact_surface;
  int count = 0;
  for (int i = 0; i < 31; ++i) count += (mask >> i) & 1;
  if (!((mask >> s) & 1) && count < kMaxContacts) c.contact_surface = mask | (1 << s);
  if (c.contact_record < 0 || t - c.last_touch > cfg_.merge_time) {
    ContactRecord r;
    r.carrier = id;
    r.region = dev_.refine_region(wc.region, wc.point);
    r.t_start = r.t_end = t;
    r.x = c.x.x(), r.y = c.x.y(), r.z = c.x.z();
    r.diameter = c.d;
    log_.contacts.push_back(r);
    c.contact_record = static_cast<int>(log_.contacts.size()) - 1;
  }
  log_.contacts[c.contact_record].touches++;
  c.last_touch = t;
  sliding(id, 0.0, t);
}

void CarrierTracker::sliding(int id, double dt, double t) {
  auto& c = c_[id];
  if (c.contact_surface <= 0) return;
  const auto& surf = dev_.surfaces();
  ContactRecord* rec = c.contact_record >= 0 ? &log_.contacts[c.contact_record] : nullptr;
  bool any = false;
  for (int s = 0; s < static_cast<int>(surf.size()); ++s) {
    if (!in_contact(c, s)) continue;
    dem::WallContact wc;
    if (!surf[s]->nearest(c.x, c.r, 0.02 * c.r, t, wc)) {
      c.contact_surface &= ~(1 << s);  // lifted off
      continue;
    }
    any = true;
    if (wc.gap < 0) c.x += (-wc.gap) * wc.normal;
    const Eigen::Vector3d& n = wc.normal;
    Eigen::Vector3d g = c.v - wc.wall_velocity;
    const double gn = g.dot(n);
    if (gn < -cfg_.v_min) {  // struck while in contact: a real impact
      log_wall_impact(id, wc, g, t);
      impulse(c, n, wc.wall_velocity, cfg_.restitution, cfg_.friction);
      c.contact_surface &= ~(1 << s);
      continue;
    }
    if (gn >= 0) continue;
    const double ke0 = kinetic(c, g);
    const double Jn = -c.m * gn;
    c.v -= gn * n;
    g = c.v - wc.wall_velocity;
    const Eigen::Vector3d sl = g - c.r * c.w.cross(n) - g.dot(n) * n;
    const double sn = sl.norm();
    if (sn > 1e-14) {
      const Eigen::Vector3d th = sl / sn;
      const double Jt = std::min(2.0 / 7.0 * c.m * sn, cfg_.friction * Jn);
      c.v -= (Jt / c.m) * th;
      c.w += (c.r * Jt / c.I) * n.cross(th);
    }
    if (cfg_.rolling_friction > 0) {  // rolling resistance: slows the rolling motion, keeps it rolling
      const Eigen::Vector3d gt = (c.v - wc.wall_velocity) - (c.v - wc.wall_velocity).dot(n) * n;
      const double gtn = gt.norm();
      if (gtn > 1e-14) {
        const double dvr = std::min(cfg_.rolling_friction * Jn / c.m, gtn);
        const Eigen::Vector3d dv = -dvr * gt / gtn;
        c.v += dv;
        c.w += n.cross(dv) / c.r;
      }
    }
    if (rec) {
      rec->dissipated += std::max(0.0, ke0 - kinetic(c, c.v - wc.wall_velocity));
      rec->slip += sn * dt;
    }
  }
  if (rec && any) {
    rec->duration += dt;
    rec->t_end = t;
    c.last_touch = t;
  }
  if (!any) c.contact_surface = 0;
}

void CarrierTracker::soft_contact(int id, int s, double t) {
  // Hertz normal force + damping (EDEM's Hertz-Mindlin form: eta = -2 sqrt(5/6) beta sqrt(S_n m*),
  // S_n = 2 E* sqrt(R* delta), beta = ln e / sqrt(ln^2 e + pi^2)) and Coulomb friction with a sticking limit,
  // integrated at ~t_c/40 during the contact only. Drag is neglected over the contact (~1 us).
  auto& c = c_[id];
  const auto& surf = dev_.surfaces();
  dem::WallContact wc;
  surf[s]->nearest(c.x, c.r, kInf, t, wc);
  const Eigen::Vector3d n = wc.normal, wv = wc.wall_velocity;
  Eigen::Vector3d g = c.v - wv;
  const double vn0 = -g.dot(n);
  const double Rs = c.r;
  const double K = 4.0 / 3.0 * e_star_wall_ * std::sqrt(Rs);
  const double tc = 2.87 * std::pow(c.m * c.m / (Rs * e_star_wall_ * e_star_wall_ * vn0), 0.2);
  const double dtc = tc / 40.0;
  const double le = std::log(std::max(cfg_.restitution, 1e-6));
  const double beta = le / std::sqrt(le * le + kPi * kPi);
  double delta = 0, tt = 0;
  for (int k = 0; k < 4000; ++k) {
    const double ddot = -g.dot(n);
    const double Sn = 2 * e_star_wall_ * std::sqrt(Rs * std::max(delta, 0.0));
    const double eta = -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(Sn * c.m);
    const double Fn = std::max(0.0, K * std::pow(std::max(delta, 0.0), 1.5) + eta * ddot);
    g += (Fn * dtc / c.m) * n;
    const Eigen::Vector3d sl = g - g.dot(n) * n - c.r * c.w.cross(n);
    const double sn = sl.norm();
    if (sn > 1e-14) {
      const Eigen::Vector3d th = sl / sn;
      const double Jt = std::min(2.0 / 7.0 * c.m * sn, cfg_.friction * Fn * dtc);
      g -= (Jt / c.m) * th;
      c.w += (c.r * Jt / c.I) * n.cross(th);
    }
    delta += -g.dot(n) * dtc;
    c.x += (g + wv) * dtc;
    tt += dtc;
    log_.counters.contact_substeps++;
    if (delta <= 0 && k > 0) break;
  }
  c.v = g + wv;
  (void)tt;
}

void CarrierTracker::wall_collision(int id, int s, double t) {
  auto& c = c_[id];
  dem::WallContact wc;
  if (!dev_.surfaces()[s]->nearest(c.x, c.r, kInf, t, wc)) return;
  if (wc.gap < 0) c.x += (-wc.gap) * wc.normal;
  const Eigen::Vector3d g = c.v - wc.wall_velocity;
  const double gn = g.dot(wc.normal);
  if (gn < -cfg_.v_min) {
    log_wall_impact(id, wc, g, t);
    if (cfg_.collision_model == CollisionModel::Soft) {
      soft_contact(id, s, t);
      push_out_of_walls(c, t);
    } else {
      impulse(c, wc.normal, wc.wall_velocity, cfg_.restitution, cfg_.friction);
    }
    c.contact_surface &= ~(1 << s);
  } else {
    begin_contact(id, s, wc, t);
  }
}

void CarrierTracker::push_out_of_walls(CarrierState& c, double t) {
  for (int pass = 0; pass < 2; ++pass)
    for (const auto& s : dev_.surfaces()) {
      dem::WallContact wc;
      if (s->nearest(c.x, c.r, 0.0, t, wc) && wc.gap < 0) c.x += (-wc.gap + 1e-12) * wc.normal;
    }
}

bool CarrierTracker::outside_envelope(const Eigen::Vector3d& x) const {
  const auto& g = dev_.params();
  const double rho2 = x.x() * x.x() + x.y() * x.y();
  if (x.z() < 0) return true;
  if (x.z() <= g.chamber_height) return rho2 > g.chamber_radius * g.chamber_radius;
  return rho2 > g.barrel_radius * g.barrel_radius;
}

void CarrierTracker::advance(int id, double t0, double t1) {
  auto& c = c_[id];
  double t = t0;
  const auto& surf = dev_.surfaces();
  const int ns = static_cast<int>(surf.size());
  const double exit_z = dev_.params().exit_z();
  int guard = 0;
  int cand[16];
  while (t < t1 - 1e-15 && c.status == 1) {
    if (++guard > 100000) {  // should never happen; keeps a pathological case from hanging the run
      log_.counters.end_reason = "step guard hit";
      break;
    }
    dem::FlowSample f = flow_.at(c.x, t);
    if (!f.fluid) {
      ++log_.counters.nonfluid_samples;
      f.k = f.epsilon = 0;
    }
    Eigen::Vector3d ueff = f.u;
    if (cfg_.turbulent_dispersion) {
      if (c.eddy.time_left <= 0) {
        const double slip = (f.u - c.v).norm();
        const double tau0 = relaxation_time(cfg_.drag_law, c.d, cfg_.density, flow_.rho_f, flow_.mu_f, slip);
        td_.renew(c.eddy, f, tau0, slip, rng_);
      }
      ueff += c.eddy.u_prime;
    }
    const Eigen::Vector3d slip = ueff - c.v;
    const double tau =
        cfg_.drag ? relaxation_time(cfg_.drag_law, c.d, cfg_.density, flow_.rho_f, flow_.mu_f, slip.norm())
                  : kInf;
    Eigen::Vector3d ab = Eigen::Vector3d::Zero();
    if (cfg_.gravity) ab += cfg_.g * (1.0 - flow_.rho_f / cfg_.density);
    Eigen::Vector3d wf = Eigen::Vector3d::Zero();
    if (cfg_.saffman || cfg_.magnus) {
      const double h = std::max(c.r, 1e-5);
      Eigen::Vector3d du[3];
      for (int a = 0; a < 3; ++a) {
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        e[a] = h;
        du[a] = (flow_.at(c.x + e, t).u - flow_.at(c.x - e, t).u) / (2 * h);  // du/dx_a
      }
      wf = Eigen::Vector3d(du[1].z() - du[2].y(), du[2].x() - du[0].z(), du[0].y() - du[1].x());
      if (cfg_.saffman) ab += saffman_force(c.d, flow_.rho_f, flow_.mu_f, slip, wf) / c.m;
      if (cfg_.magnus) ab += magnus_force(c.d, flow_.rho_f, slip, c.w - 0.5 * wf) / c.m;
    }
    const double speed = std::max({c.v.norm(), ueff.norm(), 1e-3});
    double dt = std::min(t1 - t, cfg_.max_travel / speed);
    if (cfg_.turbulent_dispersion && c.eddy.time_left < dt) dt = std::max(c.eddy.time_left, 1e-9);
    dt = std::min(dt, t1 - t);
    Eigen::Vector3d x1, v1;
    free_flight(c, f, ueff, ab, tau, dt, x1, v1);
    // ---- continuous collision detection against the surfaces the step can reach
    const double path =
        std::max(std::max(c.v.norm(), v1.norm()) * dt, (x1 - c.x).norm()) + wall_speed_max_ * dt + 1e-9;
    int nc = 0;
    dem::WallContact wc;
    for (int s = 0; s < ns; ++s) {
      if (in_contact(c, s)) continue;
      if (surf[s]->nearest(c.x, c.r, path, t, wc) && !chord_clear(s, c.x, x1, c.r)) cand[nc++] = s;
    }
    int hit = -1;
    double lam_hit = 1;
    if (nc > 0) {
      auto min_gap = [&](double lam, int& which) {
        const Eigen::Vector3d xl = c.x + lam * (x1 - c.x);
        double best = kInf;
        for (int k = 0; k < nc; ++k) {
          dem::WallContact w2;
          if (surf[cand[k]]->nearest(xl, c.r, kInf, t + lam * dt, w2) && w2.gap < best) {
            best = w2.gap;
            which = cand[k];
          }
        }
        return best;
      };
      // Conservative advancement along the chord: no candidate can be reached within its current gap, and
      // the samples are never farther apart than half a carrier radius.
      double lo = 0, lam = 0;
      int which = -1;
      double gap0 = min_gap(0.0, which);
      for (int k = 0; k < 4000 && lam < 1.0; ++k) {
        const double stepl = std::max(std::max(gap0, 0.0), 0.5 * c.r) / path;
        lo = lam;
        lam = std::min(1.0, lam + stepl);
        gap0 = min_gap(lam, which);
        if (gap0 < 0) {
          double hi = lam;
          hit = which;
          for (int it = 0; it < 40; ++it) {
            const double mid = 0.5 * (lo + hi);
            int w3 = -1;
            if (min_gap(mid, w3) < 0) {
              hi = mid;
              hit = w3;
            } else {
              lo = mid;
            }
          }
          lam_hit = lo;
          break;
        }
      }
    }
    if (hit >= 0) {
      const double dth = lam_hit * dt;
      if (dth > 0) {
        free_flight(c, f, ueff, ab, tau, dth, x1, v1);
        c.x = x1;
        c.v = v1;
        c.eddy.time_left -= dth;
        t += dth;
      }
      ++log_.counters.free_steps;
      wall_collision(id, hit, t);
      push_out_of_walls(c, t);
      continue;
    }
    if (c.contact_surface > 0 && outside_envelope(x1)) {
      // Sliding into a corner can carry the centre past the end of both patches it touches (each then reports
      // a positive rim distance). Stay put for this step and keep only the velocity along the surfaces.
      for (int s = 0; s < ns; ++s) {
        if (!in_contact(c, s)) continue;
        dem::WallContact w4;
        if (surf[s]->nearest(c.x, c.r, kInf, t, w4)) {
          const double vn = (v1 - w4.wall_velocity).dot(w4.normal);
          if (vn < 0) v1 -= vn * w4.normal;
        }
      }
      x1 = c.x;
    }
    c.x = x1;
    c.v = v1;
    if (cfg_.drag) {  // rotational drag (Stokes): the spin relaxes to half the fluid vorticity
      const double tw = cfg_.density * c.d * c.d / (60.0 * flow_.mu_f);
      c.w = 0.5 * wf + (c.w - 0.5 * wf) * std::exp(-dt / tw);
    }
    c.eddy.time_left -= dt;
    t += dt;
    ++log_.counters.free_steps;
    if (c.contact_surface > 0) sliding(id, dt, t);
    if (c.x.z() >= exit_z) {
      c.status = 2;
      auto& rec = log_.carriers[id];
      rec.exited = true;
      rec.exit_time = std::max(t - dt, t - (c.x.z() - exit_z) / std::max(c.v.z(), 1e-9));
      break;
    }
    const double rho = std::sqrt(c.x.x() * c.x.x() + c.x.y() * c.x.y());
    const auto& gp = dev_.params();
    if (c.x.z() < -c.r || (c.x.z() <= gp.chamber_height && rho > gp.chamber_radius + c.r) ||
        (c.x.z() > gp.chamber_height + c.r && rho > gp.barrel_radius + c.r) || !c.x.allFinite()) {
      c.status = 3;
      log_.carriers[id].lost = true;
      break;
    }
  }
}

void CarrierTracker::pair_collision(int a, int b, const Eigen::Vector3d& n, double t) {
  auto& A = c_[a];
  auto& B = c_[b];
  const Eigen::Vector3d g = A.v - B.v;
  const double gn = g.dot(n);
  if (gn >= 0) return;
  const double ms = A.m * B.m / (A.m + B.m);
  const Eigen::Vector3d gt = g - gn * n;
  if (-gn > cfg_.v_min) {
    const double vv = g.norm();
    for (int side = 0; side < 2; ++side) {
      const auto& me = side == 0 ? A : B;
      ImpactEvent ev;
      ev.carrier = side == 0 ? a : b;
      ev.partner_id = side == 0 ? b : a;
      ev.with_carrier = true;
      ev.t = t;
      const Eigen::Vector3d p = me.x + (side == 0 ? -1.0 : 1.0) * me.r * n;
      ev.x = p.x(), ev.y = p.y(), ev.z = p.z();
      ev.region = p.z() < dev_.params().chamber_height ? dem::kRegionCount : dem::kRegionCount + 1;
      ev.vn = -gn;
      ev.vt = gt.norm();
      ev.v = vv;
      ev.angle_deg = vv > 0 ? std::asin(std::min(1.0, -gn / vv)) * 180.0 / kPi : 90.0;
      ev.energy = 0.5 * ms * vv * vv;
      ev.energy_normal = 0.5 * ms * gn * gn;
      ev.diameter = me.d;
      log_.impacts.push_back(ev);
    }
  } else {
    ++log_.counters.micro_carrier_contacts;
  }
  const double Jn = -(1 + cfg_.carrier_restitution) * ms * gn;
  Eigen::Vector3d J = Jn * n;
  const Eigen::Vector3d s = gt - (A.r * A.w + B.r * B.w).cross(n);
  const double sn = s.norm();
  if (sn > 1e-14) {
    const Eigen::Vector3d th = s / sn;
    const double Jt = std::min(2.0 / 7.0 * ms * sn, cfg_.carrier_friction * Jn);
    J -= Jt * th;
    A.w += (A.r * Jt / A.I) * n.cross(th);
    B.w += (B.r * Jt / B.I) * n.cross(th);
  }
  A.v += J / A.m;
  B.v -= J / B.m;
}

void CarrierTracker::carrier_pairs(double t0, double t1) {
  std::vector<int> act;
  double rmax = 0, dmax = 0;
  for (int i = 0; i < static_cast<int>(c_.size()); ++i)
    if (c_[i].status == 1) {
      act.push_back(i);
      rmax = std::max(rmax, c_[i].r);
      dmax = std::max(dmax, (c_[i].x - c_[i].x_sync).norm());
    }
  if (act.size() < 2) return;
  const auto& gp = dev_.params();
  const double h = std::max(2 * rmax + dmax + 1e-9, 0.25e-3);  // floor keeps the cell array small
  const double lo_xy = -gp.chamber_radius - h, lo_z = -h;
  const int nxy = static_cast<int>(std::ceil((2 * gp.chamber_radius + 2 * h) / h)) + 1;
  const int nz = static_cast<int>(std::ceil((gp.exit_z() + 2 * h) / h)) + 1;
  const std::size_t ncell = static_cast<std::size_t>(nxy) * nxy * nz;
  if (ncell > 50'000'000) return;  // degenerate (huge displacement): skip rather than allocate
  if (head_.size() < ncell) head_.assign(ncell, -1);
  next_.assign(c_.size(), -1);
  auto cell_of = [&](const Eigen::Vector3d& p, int& ix, int& iy, int& iz) {
    ix = std::clamp(static_cast<int>((p.x() - lo_xy) / h), 0, nxy - 1);
    iy = std::clamp(static_cast<int>((p.y() - lo_xy) / h), 0, nxy - 1);
    iz = std::clamp(static_cast<int>((p.z() - lo_z) / h), 0, nz - 1);
  };
  auto lin = [&](int ix, int iy, int iz) { return (static_cast<std::size_t>(iz) * nxy + iy) * nxy + ix; };
  touched_.clear();
  for (int i : act) {
    int ix, iy, iz;
    cell_of(0.5 * (c_[i].x + c_[i].x_sync), ix, iy, iz);
    const std::size_t id = lin(ix, iy, iz);
    if (head_[id] < 0) touched_.push_back(id);
    next_[i] = head_[id];
    head_[id] = i;
  }
  for (int a : act) {
    int ix, iy, iz;
    cell_of(0.5 * (c_[a].x + c_[a].x_sync), ix, iy, iz);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int jx = ix + dx, jy = iy + dy, jz = iz + dz;
          if (jx < 0 || jy < 0 || jz < 0 || jx >= nxy || jy >= nxy || jz >= nz) continue;
          for (int b = head_[lin(jx, jy, jz)]; b >= 0; b = next_[b]) {
            if (b <= a) continue;
            ++log_.counters.pair_tests;
            auto& A = c_[a];
            auto& B = c_[b];
            const Eigen::Vector3d d0 = A.x_sync - B.x_sync, d1 = A.x - B.x, dd = d1 - d0;
            const double R = A.r + B.r;
            const double qa = dd.squaredNorm(), qb = 2 * d0.dot(dd), qc = d0.squaredNorm() - R * R;
            double lam;
            if (qc <= 0) {
              lam = 0;
            } else {
              if (qa < 1e-30) continue;
              const double disc = qb * qb - 4 * qa * qc;
              if (disc < 0) continue;
              lam = (-qb - std::sqrt(disc)) / (2 * qa);
              if (lam < 0 || lam > 1) continue;
            }
            Eigen::Vector3d dn = d0 + lam * dd;
            const double dl = dn.norm();
            if (dl < 1e-15) continue;
            const Eigen::Vector3d n = dn / dl;
            pair_collision(a, b, n, t0 + lam * (t1 - t0));
            const double dist = d1.norm();
            if (dist < R) {  // separate the end positions along the line of centres
              const Eigen::Vector3d nn = dist > 1e-15 ? Eigen::Vector3d(d1 / dist) : n;
              const double push = R - dist + 1e-12;
              A.x += push * B.m / (A.m + B.m) * nn;
              B.x -= push * A.m / (A.m + B.m) * nn;
              push_out_of_walls(A, t1);
              push_out_of_walls(B, t1);
            }
          }
        }
  }
  for (auto id : touched_) head_[id] = -1;
}

void CarrierTracker::run(const std::function<bool(double)>& progress) {
  std::vector<int> order(c_.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return c_[a].t_inject < c_[b].t_inject; });
  std::size_t next_wait = 0;
  const double dts = cfg_.sync_step;
  std::vector<int> fresh;
  long step = 0;
  log_.counters.end_reason = "time cap";
  while (true) {
    const double t1 = t_ + dts;
    fresh.clear();
    while (next_wait < order.size() && c_[order[next_wait]].t_inject < t1) {
      auto& c = c_[order[next_wait]];
      c.status = 1;
      c.x_sync = c.x;
      fresh.push_back(order[next_wait]);
      ++next_wait;
    }
    for (int i = 0; i < static_cast<int>(c_.size()); ++i) {
      if (c_[i].status != 1) continue;
      const bool is_fresh = std::find(fresh.begin(), fresh.end(), i) != fresh.end();
      advance(i, is_fresh ? std::max(t_, c_[i].t_inject) : t_, t1);
    }
    if (cfg_.carrier_carrier) carrier_pairs(t_, t1);
    t_ = t1;
    ++log_.counters.sync_steps;
    int active = 0;
    for (auto& c : c_) {
      c.x_sync = c.x;
      active += c.status == 1;
    }
    if (next_wait == order.size() && active == 0) {
      log_.counters.end_reason = "all carriers left";
      break;
    }
    if (t_ >= cfg_.end_time - 1e-12) break;
    if (progress && (++step % 2000 == 0) && !progress(t_ / cfg_.end_time)) {
      log_.counters.end_reason = "cancelled";
      break;
    }
  }
  finish();
}

void CarrierTracker::finish() {
  log_.counters.end_time = t_;
  std::stable_sort(log_.impacts.begin(), log_.impacts.end(), [](const ImpactEvent& a, const ImpactEvent& b) {
    return a.carrier != b.carrier ? a.carrier < b.carrier : a.t < b.t;
  });
  for (auto& r : log_.carriers) r.n_impacts = r.n_wall = r.n_carrier = 0;
  for (auto& ev : log_.impacts) {
    auto& r = log_.carriers[ev.carrier];
    ev.k = ++r.n_impacts;
    (ev.with_carrier ? r.n_carrier : r.n_wall)++;
  }
  std::stable_sort(log_.impacts.begin(), log_.impacts.end(),
                   [](const ImpactEvent& a, const ImpactEvent& b) { return a.t < b.t; });
}

}  // namespace dpiflow::inhaler
