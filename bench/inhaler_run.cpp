// Stage II speed: 1,000 carriers of 100 um at 40 m/s for 1.5 s of device time with carrier-carrier collisions
// and the collision log (default scene). Prints wall and CPU time per repeat and their medians
// (bench/README-inhaler.md).
//   inhaler_run [--carriers N] [--velocity V] [--end T] [--repeat R] [--model impulse|soft] [--no-pairs]
//               [--seed S] [--params JSON]   (JSON: extra stage params merged over these, e.g.
//               '{"flow": {"end_wall_through_flow": 0}}', for the sensitivity runs quoted in docs/)
//               [--where]   (one untimed run; prints where the carriers still inside sit at the end and
//               their mean velocity: the diagnosis in docs/results/inhaler-paper-findings.md)
//               [--stats]   (one untimed run; prints the mechanism diagnostics of
//               docs/results/inhaler-paper-findings.md: impacts per carrier split into wall and
//               carrier-carrier, the normal-velocity spectrum of the wall impacts, how many follow the same
//               carrier's previous wall impact within 1 ms (rebound chatter), where the carrier-carrier
//               collisions happen, exit-time quantiles and a 0.1 s time series)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include "stages/inhaler/carrier_tracker.hpp"
#include "stages/inhaler/inhaler_stage.hpp"
#include "stages/inhaler/inhaler_stats.hpp"

using namespace dpiflow;

namespace {
// Where the carriers still inside sit: in touch (centre within 2 r + 10 um) with the side wall and the top
// ("corner"), the side wall, the top, the base, else in the interior; those not touching the side wall are
// counted by radius (1 mm bins). Also their mean tangential, radial and axial velocity.
void where(const inhaler::InhalerConfig& cfg) {
  auto flow = inhaler::make_flow(cfg);
  inhaler::CarrierTracker tr(cfg, *flow);
  tr.inject_from_capsule();
  tr.run();
  const auto& g = cfg.geometry;
  int exited = 0, inside = 0, corner = 0, side = 0, grid_barrel = 0;
  int top[10] = {}, base[10] = {}, interior[10] = {};
  double vt = 0, vr = 0, vz = 0;
  for (const auto& c : tr.carriers()) {
    if (c.status == 2) ++exited;
    if (c.status != 1) continue;
    ++inside;
    const double rho = std::hypot(c.x.x(), c.x.y()), z = c.x.z(), near = 2 * c.r + 1e-5;
    if (z > g.chamber_height) {
      ++grid_barrel;
    } else {
      const bool sw = rho > g.chamber_radius - near, tp = z > g.chamber_height - near, bs = z < near;
      const int bin = std::clamp(static_cast<int>(rho * 1e3), 0, 9);
      if (sw && tp)
        ++corner;
      else if (sw)
        ++side;
      else if (tp)
        ++top[bin];
      else if (bs)
        ++base[bin];
      else
        ++interior[bin];
    }
    if (rho > 0) {
      vr += (c.v.x() * c.x.x() + c.v.y() * c.x.y()) / rho;
      vt += (-c.v.x() * c.x.y() + c.v.y() * c.x.x()) / rho;
    }
    vz += c.v.z();
  }
  std::printf("at %.3f s: exited %d, inside %d: corner (side wall + top) %d, side wall %d, grid/barrel %d\n",
              tr.time(), exited, inside, corner, side, grid_barrel);
  const char* names[3] = {"top", "base", "interior"};
  const int* counts[3] = {top, base, interior};
  for (int k = 0; k < 3; ++k) {
    std::printf("  %-8s by radius (mm bins 0-1 .. 9-10):", names[k]);
    for (int b = 0; b < 10; ++b) std::printf(" %d", counts[k][b]);
    std::printf("\n");
  }
  if (inside > 0)
    std::printf("  mean velocity of those inside: tangential %.2f, radial %.3f, axial %.3f m/s\n",
                vt / inside, vr / inside, vz / inside);
  std::printf("  carrier-carrier collisions %zu, wall impacts %zu\n",
              static_cast<std::size_t>(std::count_if(tr.log().impacts.begin(), tr.log().impacts.end(),
                                                     [](const auto& e) { return e.with_carrier; })) /
                  2,
              static_cast<std::size_t>(std::count_if(tr.log().impacts.begin(), tr.log().impacts.end(),
                                                     [](const auto& e) { return !e.with_carrier; })));
}
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
}

void stats(const inhaler::InhalerConfig& cfg) {
  const auto log = inhaler::run_inhaler(cfg);
  const auto& g = cfg.geometry;
  const double N = std::max<std::size_t>(1, log.carriers.size());
  std::size_t nw = 0, ncc = 0, chatter = 0, cc_band = 0, cc_repeat = 0, cc_slow = 0;
  std::map<std::pair<int, int>, double> pair_last;
  std::vector<double> vn, exits;
  std::vector<double> last(log.carriers.size(), -1e300);
  const double bin = 0.1;
  const int nb = static_cast<int>(std::ceil(std::max(log.counters.end_time, bin) / bin));
  std::vector<double> sw(nb), sc(nb), sx(nb), se_w(nb), se_c(nb);
  for (const auto& ev : log.impacts) {  // time order
    const int b = std::clamp(static_cast<int>(ev.t / bin), 0, nb - 1);
    if (ev.with_carrier) {
      ++ncc;
      sc[b] += 0.5;
      se_c[b] += 0.5 * ev.energy;
      if (std::hypot(ev.x, ev.y) > g.chamber_radius - 1e-3 && ev.z > g.chamber_height - 1e-3) ++cc_band;
      if (ev.vn < 1) ++cc_slow;
      if (ev.carrier < ev.partner_id) {
        auto [it, fresh] = pair_last.try_emplace({ev.carrier, ev.partner_id}, ev.t);
        if (!fresh) {
          if (ev.t - it->second < 1e-3) cc_repeat += 2;
          it->second = ev.t;
        }
      }
      continue;
    }
    ++nw;
    sw[b] += 1;
    se_w[b] += ev.energy;
    vn.push_back(ev.vn);
    if (ev.t - last[ev.carrier] < 1e-3) ++chatter;
    last[ev.carrier] = ev.t;
  }
  for (const auto& c : log.carriers)
    if (c.exited) {
      exits.push_back(c.exit_time);
      sx[std::clamp(static_cast<int>(c.exit_time / bin), 0, nb - 1)] += 1;
    }
  auto frac = [&](double lim) {
    return vn.empty()
               ? 0.0
               : double(std::count_if(vn.begin(), vn.end(), [&](double x) { return x < lim; })) / vn.size();
  };
  double ew = 0, ec = 0;
  for (int b = 0; b < nb; ++b) ew += se_w[b], ec += se_c[b];
  std::printf("V %.0f m/s, %zu carriers, device time %.3f s (%s): exited %zu\n", cfg.inlet_velocity,
              log.carriers.size(), log.counters.end_time, log.counters.end_reason.c_str(), exits.size());
  std::printf(
      "  per carrier: wall impacts %.1f, carrier-carrier collisions %.1f (log rows %.1f); "
      "wall/carrier energy %.1f\n",
      nw / N, ncc / 2 / N, log.impacts.size() / N, ec > 0 ? ew / ec : 0.0);
  std::printf(
      "  wall impacts: vn < 1 m/s %.3f, < 2 m/s %.3f, < 5 m/s %.3f; within 1 ms of the carrier's "
      "previous wall impact %.3f\n",
      frac(1), frac(2), frac(5), nw ? double(chatter) / nw : 0.0);
  std::printf(
      "  carrier-carrier collisions: in the corner band (within 1 mm of side wall and top) %.3f, "
      "same pair again within 1 ms %.3f, vn < 1 m/s %.3f; micro contacts (< v_min) %ld; enduring wall "
      "contacts %zu\n",
      ncc ? double(cc_band) / ncc : 0.0, ncc ? double(cc_repeat) / ncc : 0.0,
      ncc ? double(cc_slow) / ncc : 0.0, log.counters.micro_carrier_contacts, log.contacts.size());
  const auto sum = inhaler::summarize(log, cfg.series_bin);
  std::printf(
      "  wall impact velocity %.3f +- %.3f m/s (sd), below 45 deg %.3f; residence median %.3f s; "
      "retained %d, lost %d\n",
      sum["impact_velocity_m_s"]["mean"].get<double>(), sum["impact_velocity_m_s"]["sd"].get<double>(),
      sum["fraction_below_45_deg"].get<double>(), sum["residence_time_s"]["median"].get<double>(),
      sum["retained"].get<int>(), sum["lost"].get<int>());
  std::printf("  exit time quantiles 1%% %.3f, 10%% %.3f, 50%% %.3f, 90%% %.3f s\n", quantile(exits, 0.01),
              quantile(exits, 0.1), quantile(exits, 0.5), quantile(exits, 0.9));
  std::printf("  per 0.1 s: t0 | wall impacts | carrier-carrier collisions | exits\n");
  for (int b = 0; b < nb; ++b) std::printf("    %.1f | %.0f | %.0f | %.0f\n", b * bin, sw[b], sc[b], sx[b]);
}
}  // namespace

int main(int argc, char** argv) {
  int carriers = 1000, repeat = 3;
  double v = 40, end = 1.5;
  std::string model = "impulse";
  bool pairs = true, show_where = false, show_stats = false;
  int seed = 1;
  Json extra = Json::object();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() {
      return i + 1 < argc ? argv[++i]
                          : (std::fprintf(stderr, "%s needs a value\n", a.c_str()), std::exit(2), argv[0]);
    };
    if (a == "--carriers")
      carriers = std::atoi(next());
    else if (a == "--velocity")
      v = std::atof(next());
    else if (a == "--end")
      end = std::atof(next());
    else if (a == "--repeat")
      repeat = std::atoi(next());
    else if (a == "--model")
      model = next();
    else if (a == "--no-pairs")
      pairs = false;
    else if (a == "--seed")
      seed = std::atoi(next());
    else if (a == "--params")
      extra = Json::parse(next());
    else if (a == "--where")
      show_where = true;
    else if (a == "--stats")
      show_stats = true;
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  Json p = {{"inlet_velocity", v},
            {"carrier", {{"count", carriers}}},
            {"end_time", end},
            {"seed", seed},
            {"collision", {{"model", model}, {"carrier_carrier", pairs}}}};
  p.merge_patch(extra);
  const auto cfg = inhaler::config_from_params(p);
  if (show_stats) {
    stats(cfg);
    return 0;
  }
  if (show_where) {
    where(cfg);
    return 0;
  }
  std::vector<double> wall, cpu;
  for (int r = 0; r < repeat; ++r) {
    const auto w0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const auto log = inhaler::run_inhaler(cfg);
    const auto out = inhaler::make_output(cfg, log);
    const double c = double(std::clock() - c0) / CLOCKS_PER_SEC;
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    wall.push_back(w);
    cpu.push_back(c);
    const auto& s = out.result;
    std::printf(
        "run %d: wall %.2f s, cpu %.2f s | device time %.3f s, exited %d, retained %d, wall impacts %zu, "
        "carrier-carrier %zu, rows %zu, free steps %ld\n"
        "  wall/carrier energy %.1f, impacts/carrier %.1f, mean impact %.2f +- %.2f m/s, residence median "
        "%.3f s\n",
        r + 1, w, c, s["end_time_s"].get<double>(), s["exited"].get<int>(), s["retained"].get<int>(),
        s["wall_impacts"].get<std::size_t>(), s["carrier_impacts"].get<std::size_t>(), log.impacts.size(),
        log.counters.free_steps, s["energy_wall_to_carrier"].get<double>(),
        s["impacts_per_carrier"]["mean"].get<double>(), s["impact_velocity_m_s"]["mean"].get<double>(),
        s["impact_velocity_m_s"]["sd"].get<double>(), s["residence_time_s"]["median"].get<double>());
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  std::printf("median of %d: wall %.2f s, cpu %.2f s (%d carriers, %.0f m/s, %.2f s device time, %s%s)\n",
              repeat, wall[wall.size() / 2], cpu[cpu.size() / 2], carriers, v, end, model.c_str(),
              cfg.carrier_carrier ? ", carrier-carrier on" : ", carrier-carrier off");
  return 0;
}
