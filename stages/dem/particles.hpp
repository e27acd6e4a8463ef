// Particle state as a structure of arrays, SI units. Spheres only: position, velocity, spin, force, torque,
// radius, mass, moment of inertia, material id. `fixed` bodies keep their velocity (a coating carrier).
#pragma once
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dpiflow::dem {

using Vec3 = Eigen::Vector3d;
// The hot loops (force_loop.hpp, neighbor_list.cpp, System::step) read a std::vector<Vec3> as 3 n packed
// doubles: x[3 i + c] is component c of particle i.
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

struct Particles {
  std::vector<Vec3> x, v, w, f, t;  // position m, velocity m/s, spin rad/s, force N, torque N m
  std::vector<double> radius, mass, inv_mass, inertia, inv_inertia;
  std::vector<int> material;
  std::vector<std::uint8_t> fixed;

  std::size_t size() const { return x.size(); }
  // Adds a sphere of diameter d and density rho; returns its index.
  std::size_t add(const Vec3& pos, double diameter, double density, int material_id,
                  const Vec3& vel = Vec3::Zero(), const Vec3& spin = Vec3::Zero(), bool is_fixed = false);
  double kinetic_energy() const;  // translational + rotational, J
};

}  // namespace dpiflow::dem
