// Throughput of the particle engine on the peers' stage-I scene (../shared/bench/stage1-agglomerate, copied
// to bench/data/agglomerate-2151.data): 2,151 particles, E* = 1e8 Pa, JKR (gamma = 0.05 J/m^2, w = 2 gamma)
// between particles AND against the wall, e = 0.5 (c_n = 0.23 of the Yu form, from the e(c_n) table), mu =
// 0.5, Mindlin tangential, dt = 3.13 ns, 20,000 steps, impact at 15 m/s and 45 deg. Prints particle-steps per
// second.
//
//   dem_agglomerate [DATA_FILE (default bench/data/agglomerate-2151.data, run from the repo root)] [STEPS]
//   [SKIN_M] [WARMUP_STEPS]
// Reports wall and CPU seconds of the loop (CPU time is the fair figure on a shared, loaded machine).
// WARMUP_STEPS (default 0) are run first, untimed, one System::step() at a time, so that an instruction
// count of a later window of the run is
//   valgrind --tool=callgrind --instr-atstart=no --toggle-collect='dpiflow::dem::System::run*'
//            build/bench/dem_agglomerate bench/data/agglomerate-2151.data 600 2e-6 10000
// (the warm-up runs uninstrumented: instrumentation starts with the timed loop).
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "stages/dem/geometry/plane_wall.hpp"
#include "stages/dem/system.hpp"

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_START_INSTRUMENTATION
#endif

using namespace dpiflow::dem;

// FNV-1a over the bytes of every position, velocity and spin: equal checksums = bit-identical end states, so
// an optimisation that must not change results can be checked with one run of each build.
std::uint64_t state_checksum(const dpiflow::dem::Particles& p) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const std::vector<dpiflow::dem::Vec3>& a) {
    const auto* b = reinterpret_cast<const unsigned char*>(a.data());
    for (std::size_t k = 0; k < a.size() * sizeof(dpiflow::dem::Vec3); ++k) h = (h ^ b[k]) * 1099511628211ull;
  };
  mix(p.x);
  mix(p.v);
  mix(p.w);
  return h;
}

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : std::string("bench/data/agglomerate-2151.data");
  const long steps = argc > 2 ? std::atol(argv[2]) : 20000;
  std::ifstream f(path);
  if (!f) {
    std::cerr << "dem_agglomerate: cannot open " << path << "\n";
    return 2;
  }
  System s;
  Material m;
  m.name = "agglomerate";
  m.youngs = 1.82e8;
  m.poisson = 0.3;
  m.friction = 0.5;
  m.rolling = 0;
  m.damping_n = m.damping_t = 0.23;
  m.surface_energy = 0.05;
  const int id = s.materials.add(m);
  std::string line;
  bool atoms = false;
  while (std::getline(f, line)) {
    if (line.rfind("Atoms", 0) == 0) {
      atoms = true;
      continue;
    }
    if (!atoms || line.empty()) continue;
    std::istringstream in(line);
    long pid, type;
    double d, rho, x, y, z;
    if (!(in >> pid >> type >> d >> rho >> x >> y >> z)) continue;
    s.particles.add(Vec3(x, y, z), d, rho, id, Vec3(10.607, 0, -10.607));
  }
  s.add_wall(std::make_shared<PlaneWall>(Vec3::Zero(), Vec3::UnitZ()), id, "wall");
  s.set_effects({"jkr", "damping", "mindlin"});
  if (argc > 3) s.options.skin = std::atof(argv[3]);
  s.options.overlap_limit = 10;  // the scene's own settings; report, do not stop
  s.init(3.13e-9);
  const long warmup = argc > 4 ? std::atol(argv[4]) : 0;
  for (long k = 0; k < warmup; ++k) s.step();
  CALLGRIND_START_INSTRUMENTATION;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  s.run(steps);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  int below = 0, free_drugs = 0;
  for (std::size_t i = 1; i < s.particles.size(); ++i) {
    if (s.particles.x[i].z() < 0) ++below;
    if ((s.particles.x[i] - s.particles.x[0]).norm() > s.particles.radius[0] + 3 * s.particles.radius[i])
      ++free_drugs;
  }
  std::cout << "particles " << s.particles.size() << ", steps " << steps << " after " << warmup
            << " warm-up steps, dt 3.13e-9 s, JKR particle-particle and "
            << "particle-wall\nloop wall seconds " << sec << ", CPU seconds " << cpu
            << "\nparticle-steps/s (wall) " << s.particles.size() * steps / sec << "\nparticle-steps/s (CPU) "
            << s.particles.size() * steps / cpu << "\nneighbour rebuilds " << s.stats().rebuilds
            << "\nlane batches " << s.stats().lane_batches << ", handed back " << s.stats().lane_handbacks
            << " (DPIFLOW_LANES=0: the scalar loops)"
            << "\ndrugs away from the carrier " << free_drugs << ", centres below the wall " << below
            << "\nstate checksum " << std::hex << state_checksum(s.particles) << std::dec << "\n";
  return 0;
}
