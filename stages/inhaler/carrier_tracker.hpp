// The stage II integrator: dilute carriers, second-scale, in a frozen flow field.
//  - free flight: exact exponential integration of drag (+ body forces) over a step bounded by the travel
//  limit
//    `max_travel`, the eddy lifetime and the sync step (the particle relaxation time needs no bound: the
//    exponential update is exact for a constant fluid velocity);
//  - walls: continuous collision detection. Surfaces farther than the step's path length are skipped; for the
//    others the chord is sampled every half carrier radius and the first crossing refined by bisection, so no
//    carrier passes a wall, the grid or the capsule at any speed;
//  - impacts (approach speed > v_min): hard-sphere impulse with restitution and Coulomb friction with spin
//    (sticking limit 2/7 m |slip|), or a soft Hertz contact with damping integrated in sub-steps of ~t_c/40
//    during the contact only;
//  - slower approaches start an enduring contact: the carrier slides / rolls on the surface (normal velocity
//    removed, friction and rolling resistance as impulses) until it lifts off; logged apart;
//  - carrier-carrier: once per sync step, swept-sphere test over a uniform grid (broad phase), impulse model.
#pragma once
#include <functional>
#include <memory>
#include <vector>

#include "stages/dem/effects/turbulent_dispersion.hpp"
#include "stages/dem/flow/flow_field.hpp"
#include "stages/dem/geometry/aerolizer.hpp"
#include "stages/inhaler/collision_log.hpp"
#include "stages/inhaler/inhaler_config.hpp"

namespace dpiflow::inhaler {

struct CarrierState {
  Eigen::Vector3d x = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  Eigen::Vector3d x_sync = Eigen::Vector3d::Zero();  // position at the start of the sync step
  double d = 0, r = 0, m = 0, I = 0;
  int status = 0;  // 0 waiting, 1 active, 2 exited, 3 lost
  double t_inject = 0;
  int end = 1;              // capsule end it leaves from
  int contact_surface = 0;  // bit mask of the surfaces the carrier is in enduring contact with
  int contact_record = -1;
  double last_touch = -1e300;
  int last_contact_surface = -1;
  dem::EddyState eddy;
};

class CarrierTracker {
 public:
  // `flow` must outlive the tracker.
  CarrierTracker(const InhalerConfig& cfg, const dem::FlowField& flow);
  // Place carriers explicitly instead of the capsule injection (tests): position, velocity, diameter, time.
  void add_carrier(const Eigen::Vector3d& x, const Eigen::Vector3d& v, double diameter, double t_inject = 0);
  // Capsule injection of cfg.count carriers with sizes from the distribution (seeded).
  void inject_from_capsule();
  // Run to the end (all carriers gone) or cfg.end_time. progress(fraction) is called now and then; returning
  // false from it stops the run (cancelled).
  void run(const std::function<bool(double)>& progress = {});
  const RunLog& log() const { return log_; }
  RunLog& log() { return log_; }
  const std::vector<CarrierState>& carriers() const { return c_; }
  const dem::Aerolizer& device() const { return dev_; }
  double time() const { return t_; }
  // Make a waiting carrier active at its current position (tests drive advance() themselves).
  void activate(int id) {
    c_[id].status = 1;
    c_[id].x_sync = c_[id].x;
  }
  CarrierState& carrier(int id) { return c_[id]; }
  // Advance one carrier alone to t1 (walls only; used by run() and by tests).
  void advance(int id, double t0, double t1);

 private:
  void free_flight(const CarrierState& c, const dem::FlowSample& f, const Eigen::Vector3d& ueff,
                   const Eigen::Vector3d& abody, double tau, double dt, Eigen::Vector3d& x1,
                   Eigen::Vector3d& v1) const;
  void wall_collision(int id, int surface, double t);
  void impulse(CarrierState& c, const Eigen::Vector3d& n, const Eigen::Vector3d& wall_v, double e, double mu);
  void soft_contact(int id, int surface, double t);
  void log_wall_impact(int id, const dem::WallContact& wc, const Eigen::Vector3d& g, double t);
  void begin_contact(int id, int surface, const dem::WallContact& wc, double t);
  void sliding(int id, double dt, double t);
  void carrier_pairs(double t0, double t1);
  void pair_collision(int a, int b, const Eigen::Vector3d& n, double t);
  void push_out_of_walls(CarrierState& c, double t);
  void finish();
  bool outside_envelope(const Eigen::Vector3d& x) const;
  bool chord_clear(int s, const Eigen::Vector3d& x0, const Eigen::Vector3d& x1, double r) const;
  struct SurfaceKind {
    int kind = 0;  // 0 other, 1 disk, 2 inner cylinder
    double z0 = 0, z1 = 0, R = 0;
    int side = 1;
  };
  std::vector<SurfaceKind> kinds_;

  InhalerConfig cfg_;
  const dem::FlowField& flow_;
  dem::Aerolizer dev_;
  dem::TurbulentDispersion td_;
  dem::Xoshiro256 rng_;
  std::vector<CarrierState> c_;
  RunLog log_;
  double t_ = 0;
  double wall_speed_max_ = 0;
  double e_star_wall_ = 0, e_star_pair_ = 0;
  // broad-phase grid
  std::vector<int> head_, next_;
  std::vector<std::size_t> touched_;
};

}  // namespace dpiflow::inhaler
