// What a stage II run records: one ImpactEvent per impact, one ContactRecord per enduring contact, one
// CarrierRecord per carrier (docs/views.md, view `collision`).
#pragma once
#include <string>
#include <vector>

namespace dpiflow::inhaler {

struct ImpactEvent {
  int carrier = 0;
  int k = 0;  // 1-based index in that carrier's history (set after the run)
  double t = 0;
  bool with_carrier = false;
  int partner_id = 0;  // other carrier's id, or the wall region index
  int region = 0;      // AerolizerRegion for walls; for carrier pairs the region nearest the contact point
  double x = 0, y = 0, z = 0;
  double vn = 0, vt = 0, v = 0, angle_deg = 0;
  double energy = 0,
         energy_normal = 0;  // 0.5 m* |g|^2 and 0.5 m* g_n^2 (m* = m for walls, reduced for pairs)
  double diameter = 0;
};

struct ContactRecord {
  int carrier = 0;
  int region = 0;
  double t_start = 0, t_end = 0;
  double duration = 0;         // time actually in contact
  double slip = 0;             // m slid at the contact point
  double dissipated = 0;       // J removed by the contact (normal and friction impulses)
  int touches = 0;             // touch-downs merged into this record
  double x = 0, y = 0, z = 0;  // where it began
  double diameter = 0;
};

struct CarrierRecord {
  int id = 0;
  double diameter = 0;
  double t_inject = 0;
  bool exited = false;
  double exit_time = 0;
  int n_impacts = 0;
  int n_wall = 0, n_carrier = 0;
  bool lost = false;  // left the fluid volume without crossing the exit (a bug; counted and reported)
};

struct RunCounters {
  long free_steps = 0;
  long contact_substeps = 0;
  long sync_steps = 0;
  long pair_tests = 0;
  long micro_carrier_contacts = 0;  // carrier-carrier touches below v_min (not impacts)
  long nonfluid_samples = 0;
  double end_time = 0;
  std::string end_reason;
};

struct RunLog {
  std::vector<ImpactEvent> impacts;
  std::vector<ContactRecord> contacts;
  std::vector<CarrierRecord> carriers;
  RunCounters counters;
};

}  // namespace dpiflow::inhaler
