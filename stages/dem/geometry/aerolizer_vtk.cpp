#include "stages/dem/geometry/aerolizer_vtk.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace dpiflow::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;

struct Mesh {
  std::vector<Eigen::Vector3d> pts;
  std::vector<std::vector<long>> polys;
  std::vector<int> region;
  long add(const Eigen::Vector3d& p) {
    pts.push_back(p);
    return static_cast<long>(pts.size()) - 1;
  }
  void quad(long a, long b, long c, long d, int reg) {
    polys.push_back({a, b, c, d});
    region.push_back(reg);
  }
  void tri(long a, long b, long c, int reg) {
    polys.push_back({a, b, c});
    region.push_back(reg);
  }
};

// Surface of revolution about z through the (rho, z) profile points; `reg` per segment of the profile.
void revolve(Mesh& m, const std::vector<std::array<double, 2>>& profile, int n, int reg) {
  std::vector<std::vector<long>> ring(profile.size());
  for (std::size_t k = 0; k < profile.size(); ++k)
    for (int i = 0; i < n; ++i) {
      const double a = 2 * kPi * i / n;
      ring[k].push_back(m.add({profile[k][0] * std::cos(a), profile[k][0] * std::sin(a), profile[k][1]}));
    }
  for (std::size_t k = 0; k + 1 < profile.size(); ++k)
    for (int i = 0; i < n; ++i) {
      const int j = (i + 1) % n;
      m.quad(ring[k][i], ring[k][j], ring[k + 1][j], ring[k + 1][i], reg);
    }
}

void capsule_mesh(Mesh& m, const CapsuleWall& cap, double t, int n) {
  const Eigen::Vector3d ax = cap.axis(t), ctr(0, 0, cap.zc());
  const Eigen::Vector3d u = Eigen::Vector3d::UnitZ(), w = ax.cross(u);
  const double a = cap.radius(), h = cap.half_length() - a;
  // Profile along the axis: hemisphere (-), cylinder, hemisphere (+), as (s, radius) pairs.
  std::vector<std::array<double, 2>> prof;
  const int nh = std::max(4, n / 8);
  for (int k = 0; k <= nh; ++k) {
    const double phi = kPi / 2 * (1.0 - double(k) / nh);
    prof.push_back({-h - a * std::sin(phi), a * std::cos(phi)});
  }
  for (int k = 0; k <= nh; ++k) {
    const double phi = kPi / 2 * double(k) / nh;
    prof.push_back({h + a * std::sin(phi), a * std::cos(phi)});
  }
  std::vector<std::vector<long>> ring(prof.size());
  for (std::size_t k = 0; k < prof.size(); ++k)
    for (int i = 0; i < n; ++i) {
      const double b = 2 * kPi * i / n;
      ring[k].push_back(m.add(ctr + prof[k][0] * ax + prof[k][1] * (std::cos(b) * u + std::sin(b) * w)));
    }
  for (std::size_t k = 0; k + 1 < prof.size(); ++k)
    for (int i = 0; i < n; ++i) {
      const int j = (i + 1) % n;
      m.quad(ring[k][i], ring[k][j], ring[k + 1][j], ring[k + 1][i], kCapsule);
    }
}

// One face of the grid (z = zf): each pitch cell inside the plate is a square; cells with a hole are drawn as
// a ring of quads between the hole rim and the square's edge. Hole walls are short cylinders.
void grid_mesh(Mesh& m, const PerforatedPlate& g, int nseg) {
  const double p = g.pitch(), a = g.hole_radius(), R = g.radius();
  const int n = static_cast<int>(std::ceil(R / p)) + 1;
  const int hs = std::max(8, nseg / 4);
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) {
      const double cx = i * p, cy = j * p;
      if (std::hypot(cx, cy) > R - 0.5 * p) continue;  // cells at the rim are left out of the picture
      double hx, hy;
      const bool open = g.hole_centre(cx, cy, hx, hy);
      for (double zf : {g.zb(), g.zt()}) {
        if (!open) {
          long q[4];
          const double dx[4] = {-1, 1, 1, -1}, dy[4] = {-1, -1, 1, 1};
          for (int k = 0; k < 4; ++k) q[k] = m.add({cx + 0.5 * p * dx[k], cy + 0.5 * p * dy[k], zf});
          m.quad(q[0], q[1], q[2], q[3], kGridFace);
          continue;
        }
        std::vector<long> in, out;
        for (int k = 0; k < hs; ++k) {
          const double b = 2 * kPi * k / hs, c = std::cos(b), s = std::sin(b);
          const double sc = 0.5 * p / std::max(std::abs(c), std::abs(s));  // ray to the square's edge
          in.push_back(m.add({cx + a * c, cy + a * s, zf}));
          out.push_back(m.add({cx + sc * c, cy + sc * s, zf}));
        }
        for (int k = 0; k < hs; ++k) {
          const int l = (k + 1) % hs;
          m.quad(in[k], out[k], out[l], in[l], kGridFace);
        }
      }
      if (open) {
        std::vector<long> lo, hi;
        for (int k = 0; k < hs; ++k) {
          const double b = 2 * kPi * k / hs;
          lo.push_back(m.add({cx + a * std::cos(b), cy + a * std::sin(b), g.zb()}));
          hi.push_back(m.add({cx + a * std::cos(b), cy + a * std::sin(b), g.zt()}));
        }
        for (int k = 0; k < hs; ++k) {
          const int l = (k + 1) % hs;
          m.quad(lo[k], lo[l], hi[l], hi[k], kGridHole);
        }
      }
    }
}

}  // namespace

VtkMeshStats write_aerolizer_vtk(const Aerolizer& dev, const std::string& path, double t, int segments) {
  const auto& p = dev.params();
  const int n = std::max(8, segments);
  Mesh m;
  // chamber base (disk as rings, centre as triangles)
  {
    const long c = m.add({0, 0, 0});
    std::vector<std::array<double, 2>> prof;
    for (int k = 1; k <= 4; ++k) prof.push_back({p.chamber_radius * k / 4.0, 0.0});
    std::vector<long> first;
    for (int i = 0; i < n; ++i) {
      const double b = 2 * kPi * i / n;
      first.push_back(m.add({prof[0][0] * std::cos(b), prof[0][0] * std::sin(b), 0.0}));
    }
    for (int i = 0; i < n; ++i) m.tri(c, first[i], first[(i + 1) % n], kChamberBase);
    revolve(m, prof, n, kChamberBase);
  }
  revolve(m,
          {{p.chamber_radius, 0.0}, {p.chamber_radius, p.slot_height}, {p.chamber_radius, p.chamber_height}},
          n, kSideWall);
  revolve(m, {{p.chamber_radius, p.chamber_height}, {p.barrel_radius, p.chamber_height}}, n, kChamberTop);
  revolve(m, {{p.barrel_radius, p.chamber_height}, {p.barrel_radius, p.exit_z()}}, n, kBarrel);
  capsule_mesh(m, dev.capsule(), t, n / 2);
  grid_mesh(m, dev.grid(), n);
  // Relabel the side-wall / base facets downstream of the slots (region of their centroid).
  for (std::size_t i = 0; i < m.polys.size(); ++i) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (long v : m.polys[i]) c += m.pts[v];
    c /= double(m.polys[i].size());
    m.region[i] = dev.refine_region(m.region[i], c);
  }
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  f.precision(9);
  f << "# vtk DataFile Version 3.0\ndpiflow Aerolizer wall surfaces (regions: ";
  for (std::size_t i = 0; i < aerolizer_region_names().size(); ++i)
    f << (i ? " " : "") << i << "=" << aerolizer_region_names()[i];
  f << ")\nASCII\nDATASET POLYDATA\nPOINTS " << m.pts.size() << " double\n";
  for (const auto& q : m.pts) f << q.x() << " " << q.y() << " " << q.z() << "\n";
  long size = 0;
  for (const auto& poly : m.polys) size += static_cast<long>(poly.size()) + 1;
  f << "POLYGONS " << m.polys.size() << " " << size << "\n";
  for (const auto& poly : m.polys) {
    f << poly.size();
    for (long v : poly) f << " " << v;
    f << "\n";
  }
  f << "CELL_DATA " << m.polys.size() << "\nSCALARS region int 1\nLOOKUP_TABLE default\n";
  for (int r : m.region) f << r << "\n";
  if (!f) throw std::runtime_error("error while writing " + path);
  return {static_cast<long>(m.pts.size()), static_cast<long>(m.polys.size())};
}

}  // namespace dpiflow::dem
