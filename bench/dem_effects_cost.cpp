// Effects on demand: the cost of a contact-only scene (hertz + damping + mindlin) in the normal build, where
// the force loop is compiled for every effect combination and picked once in System::init(), against the
// same scene in a build where the other effects do not exist (-DDPIFLOW_DEM_ONLY_CONTACT: the dispatch table
// in stages/dem/system.cpp holds only the hertz/damping/mindlin loops). bench/dem_effects_cost.sh runs both
// under callgrind and prints the ratio of their instruction counts (issue 3: within 2%).
//
//   dem_effects_cost [STEPS (default 400)]
//
// Scene: 1,000 spheres of 2 um (E = 1e8 Pa, mu 0.5, c_n = c_t = 0.3) on a 10 x 10 x 10 lattice with 1.98 um
// spacing (every neighbour pair overlaps by 20 nm), random velocities of up to 0.5 m/s, resting on a floor.
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <random>

#include "stages/dem/geometry/plane_wall.hpp"
#include "stages/dem/system.hpp"

using namespace dpiflow::dem;

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 400;
  System s;
  Material m;
  m.name = "drug";
  m.density = 1490;
  m.youngs = 1e8;
  m.poisson = 0.3;
  m.friction = 0.5;
  m.rolling = 0;
  m.damping_n = m.damping_t = 0.3;
  const int id = s.materials.add(m);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const double d = 2e-6, a = 1.98e-6;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 10; ++k)
        s.particles.add(Vec3(i * a, j * a, 0.99e-6 + k * a), d, 1490, id, Vec3(u(rng), u(rng), u(rng)));
  s.add_wall(std::make_shared<PlaneWall>(Vec3::Zero(), Vec3::UnitZ()), id, "floor");
  s.set_effects({"hertz", "damping", "mindlin"});
  s.init(2e-9);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  s.run(steps);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
#ifdef DPIFLOW_DEM_ONLY_CONTACT
  const char* build = "contact-only build (-DDPIFLOW_DEM_ONLY_CONTACT)";
#else
  const char* build = "normal build (every effect combination compiled)";
#endif
  std::cout << build << "\nparticles " << s.particles.size() << ", steps " << steps
            << ", effects hertz damping "
            << "mindlin\nloop wall seconds " << sec << ", CPU seconds " << cpu << "\nparticle-steps/s (CPU) "
            << static_cast<double>(s.particles.size()) * static_cast<double>(steps) / cpu
            << "\nkinetic energy at the end " << s.particles.kinetic_energy() << " J\n";
  return 0;
}
