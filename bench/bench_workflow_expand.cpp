// Parse, validate, expand and hash a large workflow (a grid of impact-like tasks with a prerequisite and a
// fan-in). Usage: bench_workflow_expand [TASKS=100000] [REPEATS=5]. Prints the median wall time, tasks/s and
// the peak RSS. Figures and the exact command: bench/README-workflow.md.
#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "engine/core/registry.hpp"
#include "engine/workflow.hpp"

using namespace dpiflow;

namespace {

ParamSpec num(std::string path, std::string unit, std::string display, Json def, double lo, double hi) {
  ParamSpec p;
  p.path = std::move(path);
  p.unit = std::move(unit);
  p.display_unit = std::move(display);
  p.default_value = std::move(def);
  p.min = lo;
  p.max = hi;
  return p;
}

StageOutput nothing(const StageInput&, StageContext&) {
  return {};
}

void register_bench_stages(StageRegistry& r) {
  std::vector<ParamSpec> carrier = {num("carrier.diameter", "m", "um", nullptr, 1e-6, 1e-3),
                                    num("carrier.density", "kg/m^3", "", 1500, 100, 1e4),
                                    num("carrier.youngs_modulus", "Pa", "GPa", "3 GPa", 1e6, 1e12),
                                    num("carrier.poisson", "", "", 0.3, 0, 0.5),
                                    num("drug.diameter", "m", "um", "2 um", 1e-7, 1e-4),
                                    num("drug.density", "kg/m^3", "", 1500, 100, 1e4)};
  StageSpec c;
  c.name = "coating";
  c.version = "1";
  c.params = carrier;
  c.run = nothing;
  r.add(c);
  StageSpec s;
  s.name = "impact";
  s.version = "1";
  s.params = carrier;
  for (auto p : {num("velocity", "m/s", "", nullptr, 0, 100),
                 num("angle", "rad", "deg", "90 deg", 0, std::numbers::pi / 2),
                 num("shear_velocity", "m/s", "", 0, 0, 100), num("wall.hamaker", "J", "", 6.5e-20, 0, 1e-18),
                 num("end_time", "s", "us", "50 us", 0, 1)})
    s.params.push_back(p);
  ParamSpec orient;
  orient.path = "orientation";
  orient.type = ParamType::Integer;
  orient.default_value = 0;
  s.params.push_back(orient);
  s.presets = {{"materials", {{"lactose", {{"density", "1540 kg/m^3"}, {"youngs_modulus", "3.2 GPa"}}}}}};
  s.prerequisite = Prerequisite{"coating", [](const Json& p) {
                                  return Json{{"carrier", p["carrier"]}, {"drug", p["drug"]}};
                                }};
  s.run = nothing;
  r.add(s);
  StageSpec f;
  f.name = "surface";
  f.version = "1";
  f.params = {};
  f.run = nothing;
  r.add(f);
}

std::string levels(int n, double lo, double step, const char* unit) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%g %s", i ? ", " : "", lo + i * step, unit);
    s += buf;
  }
  return s + "]";
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double heap_mb() {
  return static_cast<double>(mallinfo2().uordblks) / 1048576.0;
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  const long tasks = argc > 1 ? std::atol(argv[1]) : 100000;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 5;
  // diameters x velocities x angles ~= tasks, 10 diameters
  const int nd = 10;
  const int rest = static_cast<int>(tasks / nd);
  const int nv = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(rest))));
  const int na = std::max(1, rest / nv);
  const std::string yaml =
      "campaign: bench\ntasks:\n  impact:\n    stage: impact\n"
      "    params: {carrier: {material: lactose}, shear_velocity: 20 m/s, wall.hamaker: 6e-20}\n"
      "    sweep:\n      carrier.diameter: " +
      levels(nd, 50, 10, "um") + "\n      velocity: " + levels(nv, 1, 0.01, "m/s") +
      "\n      angle: " + levels(na, 1, 89.0 / na, "deg") +
      "\n  surface:\n    stage: surface\n    needs: impact\n    group_by: carrier.diameter\n";
  StageRegistry reg;
  register_bench_stages(reg);
  std::vector<double> secs, cpu;
  std::size_t n = 0;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_seconds();
    Workflow wf = parse_workflow(yaml, "bench.yaml", reg);
    const auto t1 = std::chrono::steady_clock::now();
    cpu.push_back(cpu_seconds() - c0);
    secs.push_back(std::chrono::duration<double>(t1 - t0).count());
    n = wf.tasks.size();
  }
  std::sort(secs.begin(), secs.end());
  std::sort(cpu.begin(), cpu.end());
  const double med = secs[secs.size() / 2];
  const double cmed = cpu[cpu.size() / 2];
  std::printf("tasks %zu (%d x %d x %d impacts + %d coatings + %d surfaces)\n", n, nd, nv, na, nd, nd);
  std::printf("parse+validate+expand+hash: median %.3f s over %d runs (min %.3f, max %.3f) = %.0f tasks/s\n",
              med, repeats, secs.front(), secs.back(), static_cast<double>(n) / med);
  std::printf("CPU time (user+sys): median %.3f s = %.0f tasks/s per core\n", cmed,
              static_cast<double>(n) / cmed);
  std::printf("peak RSS %.1f MB\n", peak_rss_mb());
  // what the finished Workflow holds, per task (live heap, glibc mallinfo2)
  const double h0 = heap_mb();
  Workflow wf = parse_workflow(yaml, "bench.yaml", reg);
  const double h1 = heap_mb();
  for (auto& t : wf.tasks) t.params = Json();
  const double h2 = heap_mb();
  for (auto& t : wf.tasks) t.labels = Json();
  const double h3 = heap_mb();
  const double per = 1048576.0 / static_cast<double>(wf.tasks.size());
  std::printf(
      "live heap of the Workflow: %.1f MB = %.0f B/task (params %.0f B, labels %.0f B, rest %.0f B)\n",
      h1 - h0, (h1 - h0) * per, (h1 - h2) * per, (h2 - h3) * per, (h3 - h0) * per);
  return 0;
}
