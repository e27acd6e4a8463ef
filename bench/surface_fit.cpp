// Fitting the paper's design: 3 carrier sizes x 4 velocities x 6 angles x 4 orientations, 4 responses, each
// with leave-one-out cross-validation (and the Ceres cross-check), through the surface stage's run function.
// Usage: surface_fit [repetitions=21] [cross_validation=loo|kfold|none]. Prints the median wall time of one
// full campaign fit (12 surfaces) and of one surface. Command and figures: bench/README-surface.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <numbers>
#include <string>
#include <vector>

#include "engine/core/stage.hpp"
#include "stages/surface/register.hpp"

using namespace dpiflow;

namespace {

StageInput group(double d, const StageSpec& spec, const std::string& cv) {
  StageInput in;
  in.params = Json::object();
  for (const auto& p : spec.params) in.params[p.path] = p.default_value;
  in.params["cross_validation"] = cv;
  int k = 0;
  for (double v : {5.0, 10.0, 15.0, 20.0})
    for (double t : {15.0, 30.0, 45.0, 60.0, 75.0, 90.0})
      for (int o = 0; o < 4; ++o, ++k) {
        double af = 0.02 + 0.01 * v + 0.0005 * t + 0.003 * std::sin(1.3 * k);
        double dp = 0.01 + 0.002 * v + 0.0002 * t + 0.002 * std::cos(0.7 * k);
        UpstreamInput u;
        u.name = u.stage = "impact";
        u.key = "bench" + std::to_string(k);
        u.params = {{"velocity", v},
                    {"angle", t * std::numbers::pi / 180},
                    {"orientation", o},
                    {"carrier", {{"diameter", d}}}};
        u.result = {{"aerosol_fraction", af},
                    {"dpf_loaded", dp},
                    {"rpf_loaded", 1 - af - dp},
                    {"fpf_loaded", 0.6 * af},
                    {"fpf_aerosol", 0.6}};
        in.upstream.push_back(u);
      }
  return in;
}

}  // namespace

int main(int argc, char** argv) {
  int reps = argc > 1 ? std::atoi(argv[1]) : 21;
  std::string cv = argc > 2 ? argv[2] : "loo";
  auto spec = surface::surface_stage_spec();
  std::vector<StageInput> groups;
  for (double d : {70e-6, 100e-6, 130e-6}) groups.push_back(group(d, spec, cv));
  StageContext ctx;
  std::vector<double> times, cpu;
  double checksum = 0;
  for (int r = 0; r < reps; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    std::clock_t c0 = std::clock();
    for (const auto& g : groups) {
      auto out = spec.run(g, ctx);
      checksum += out.result["surfaces"]["fpf_loaded"]["coefficients"]["a"].get<double>();
    }
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    cpu.push_back(double(std::clock() - c0) / CLOCKS_PER_SEC);
  }
  std::sort(times.begin(), times.end());
  std::sort(cpu.begin(), cpu.end());
  double med = times[times.size() / 2];
  std::printf("paper design: 3 sizes x 96 impacts, 4 responses, cross_validation=%s, %d repetitions\n",
              cv.c_str(), reps);
  std::printf(
      "median %.2f ms per campaign fit (12 surfaces), %.3f ms per surface; min %.2f ms, max %.2f ms\n",
      med * 1e3, med * 1e3 / 12, times.front() * 1e3, times.back() * 1e3);
  std::printf("median CPU time %.2f ms per campaign fit\n", cpu[cpu.size() / 2] * 1e3);
  std::printf("checksum %.12g\n", checksum / reps);
  return 0;
}
