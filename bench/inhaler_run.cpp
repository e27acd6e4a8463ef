// Stage II speed: 1,000 carriers of 100 um at 40 m/s for 1.5 s of device time with carrier-carrier collisions
// and the collision log (default scene). Prints wall and CPU time per repeat and their medians
// (bench/README-inhaler.md).
//   inhaler_run [--carriers N] [--velocity V] [--end T] [--repeat R] [--model impulse|soft] [--no-pairs]
//               [--seed S] [--params JSON]   (JSON: extra stage params merged over these, e.g.
//               '{"flow": {"end_wall_through_flow": 0}}', for the sensitivity runs quoted in docs/)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "stages/inhaler/inhaler_stage.hpp"

using namespace dpiflow;

int main(int argc, char** argv) {
  int carriers = 1000, repeat = 3;
  double v = 40, end = 1.5;
  std::string model = "impulse";
  bool pairs = true;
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
              pairs ? ", carrier-carrier on" : ", carrier-carrier off");
  return 0;
}
