#include "stages/inhaler/inhaler_stats.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "stages/dem/geometry/aerolizer.hpp"

namespace dpiflow::inhaler {

std::string region_name(int region) {
  const auto& names = dem::aerolizer_region_names();
  if (region >= 0 && region < static_cast<int>(names.size())) return names[region];
  if (region == dem::kRegionCount) return "chamber";
  if (region == dem::kRegionCount + 1) return "barrel";
  return "unknown";
}

Histogram histogram(const std::vector<double>& v, double lo, double hi, int bins) {
  Histogram h;
  if (!(hi > lo)) hi = lo + 1;
  for (int i = 0; i <= bins; ++i) h.edges.push_back(lo + (hi - lo) * i / bins);
  h.counts.assign(bins, 0.0);
  for (double x : v) {
    int b = static_cast<int>(std::floor((x - lo) / (hi - lo) * bins));
    h.counts[std::clamp(b, 0, bins - 1)] += 1;
  }
  return h;
}

namespace {
struct Moments {
  double mean = 0, sd = 0, median = 0, min = 0, max = 0;
  std::size_t n = 0;
};
Moments moments(std::vector<double> v) {
  Moments m;
  m.n = v.size();
  if (v.empty()) return m;
  std::sort(v.begin(), v.end());
  m.min = v.front();
  m.max = v.back();
  m.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  m.mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  double s = 0;
  for (double x : v) s += (x - m.mean) * (x - m.mean);
  m.sd = v.size() > 1 ? std::sqrt(s / (v.size() - 1)) : 0.0;
  return m;
}
Json mjson(const Moments& m) {
  return Json{{"n", m.n},           {"mean", m.mean}, {"sd", m.sd},
              {"median", m.median}, {"min", m.min},   {"max", m.max}};
}
}  // namespace

Json summarize(const RunLog& log, double bin) {
  Json out = Json::object();
  const std::size_t N = log.carriers.size();
  std::size_t exited = 0, lost = 0;
  std::vector<double> residence, per_carrier, per_carrier_wall;
  for (const auto& c : log.carriers) {
    if (c.exited) {
      ++exited;
      residence.push_back(c.exit_time - c.t_inject);
    }
    lost += c.lost;
    per_carrier.push_back(c.n_impacts);
    per_carrier_wall.push_back(c.n_wall);
  }
  out["carriers"] = N;
  out["exited"] = exited;
  out["retained"] = N - exited - lost;
  out["lost"] = lost;
  out["end_time_s"] = log.counters.end_time;
  out["end_reason"] = log.counters.end_reason;

  std::vector<double> wv, wa, cv;
  double ew = 0, ec = 0;
  std::map<std::string, double> e_region, n_region, v_region;
  const double tend = std::max(log.counters.end_time, bin);
  const int nb = std::max(1, static_cast<int>(std::ceil(tend / bin)));
  std::vector<double> s_wn(nb, 0), s_cn(nb, 0), s_we(nb, 0), s_ce(nb, 0), s_exit(nb, 0);
  for (const auto& ev : log.impacts) {
    const int b = std::clamp(static_cast<int>(ev.t / bin), 0, nb - 1);
    if (ev.with_carrier) {
      cv.push_back(ev.v);
      ec += 0.5 * ev.energy;  // two rows per collision
      s_cn[b] += 0.5;
      s_ce[b] += 0.5 * ev.energy;
    } else {
      wv.push_back(ev.v);
      wa.push_back(ev.angle_deg);
      ew += ev.energy;
      s_wn[b] += 1;
      s_we[b] += ev.energy;
      const std::string rn = region_name(ev.region);
      e_region[rn] += ev.energy;
      n_region[rn] += 1;
      v_region[rn] += ev.v;
    }
  }
  for (const auto& c : log.carriers)
    if (c.exited) s_exit[std::clamp(static_cast<int>(c.exit_time / bin), 0, nb - 1)] += 1;
  const auto mw = moments(wv);
  out["wall_impacts"] = wv.size();
  out["carrier_impacts"] = cv.size() / 2;  // collisions (each logged for both carriers)
  out["impacts_per_carrier"] = mjson(moments(per_carrier));
  out["wall_impacts_per_carrier"] = mjson(moments(per_carrier_wall));
  out["impact_velocity_m_s"] = mjson(mw);
  out["impact_velocity_histogram"] = histogram(wv, 0, std::max(1.0, std::ceil(mw.max)), 40).to_json();
  out["carrier_impact_velocity_m_s"] = mjson(moments(cv));
  const auto ma = moments(wa);
  out["impact_angle_deg"] = mjson(ma);
  out["impact_angle_histogram"] = histogram(wa, 0, 90, 9).to_json();
  double below45 = 0;
  for (double a : wa) below45 += a < 45;
  out["fraction_below_45_deg"] = wa.empty() ? 0.0 : below45 / wa.size();
  double pmax = per_carrier.empty() ? 1 : *std::max_element(per_carrier.begin(), per_carrier.end());
  out["impacts_per_carrier_histogram"] = histogram(per_carrier, 0, std::max(1.0, pmax + 1), 20).to_json();
  out["energy_wall_j"] = ew;
  out["energy_carrier_j"] = ec;
  out["energy_wall_to_carrier"] = ec > 0 ? ew / ec : 0.0;
  Json reg = Json::object();
  for (const auto& [k, e] : e_region)
    reg[k] =
        Json{{"impacts", n_region[k]}, {"energy_j", e}, {"mean_velocity_m_s", v_region[k] / n_region[k]}};
  out["by_region"] = reg;
  std::vector<double> tc(nb);
  for (int i = 0; i < nb; ++i) tc[i] = (i + 0.5) * bin;
  out["time_series"] = Json{{"t_s", tc},
                            {"wall_count", s_wn},
                            {"carrier_count", s_cn},
                            {"wall_energy_j", s_we},
                            {"carrier_energy_j", s_ce},
                            {"exits", s_exit}};
  const auto mr = moments(residence);
  out["residence_time_s"] = mjson(mr);
  out["residence_time_histogram"] = histogram(residence, 0, std::max(bin, mr.max), 20).to_json();
  double cdur = 0, cdis = 0;
  for (const auto& c : log.contacts) cdur += c.duration, cdis += c.dissipated;
  out["enduring_contacts"] =
      Json{{"count", log.contacts.size()}, {"duration_s", cdur}, {"dissipated_j", cdis}};
  const auto& k = log.counters;
  out["counters"] = Json{{"free_steps", k.free_steps},
                         {"contact_substeps", k.contact_substeps},
                         {"sync_steps", k.sync_steps},
                         {"pair_tests", k.pair_tests},
                         {"micro_carrier_contacts", k.micro_carrier_contacts},
                         {"nonfluid_samples", k.nonfluid_samples}};
  return out;
}

}  // namespace dpiflow::inhaler
