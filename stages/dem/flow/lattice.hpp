// `lattice`: a flow field imported from any CFD code as a regular Cartesian lattice in CSV, SI units:
//   x,y,z,Ux,Uy,Uz[,k,epsilon]     (a header line is optional; with one, columns are found by name)
// Points outside the fluid are simply absent (OpenFOAM drops them) and count as solid. Rows may come in any
// order: each is snapped to its lattice index by rounding. Interpolation is trilinear over the fluid corners
// of the cell (weights renormalised when some corners are solid); a point whose 8 corners are all solid is
// not fluid. The field was computed for `reference_velocity` (inlet velocity V_ref); `set_velocity(V)`
// rescales it (u * V/V_ref, k * (V/V_ref)^2, epsilon * (V/V_ref)^3), as the flow is Reynolds-independent
// (physics-stage2 s.2).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "stages/dem/flow/flow_field.hpp"

namespace dpiflow::dem {

class LatticeFlow : public FlowField {
 public:
  // Parse a CSV file; throws std::runtime_error("FILE:LINE: message") on bad input.
  static LatticeFlow from_csv(const std::string& path, double reference_velocity);
  // Same from text already in memory (`label` is used in messages).
  static LatticeFlow from_csv_text(const std::string& text, const std::string& label,
                                   double reference_velocity);

  FlowSample at(const Eigen::Vector3d& x, double t) const override;
  double reference_velocity() const override { return V_; }
  void set_velocity(double v) { V_ = v; }
  double lattice_reference_velocity() const { return Vref_; }

  const Eigen::Vector3d& origin() const { return origin_; }
  const Eigen::Vector3d& spacing() const { return h_; }
  int nx() const { return n_[0]; }
  int ny() const { return n_[1]; }
  int nz() const { return n_[2]; }
  std::size_t fluid_points() const { return count_; }
  bool has_turbulence() const { return has_k_; }

 private:
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * n_[1] + j) * n_[0] + i;
  }
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero(), h_ = Eigen::Vector3d::Ones();
  int n_[3] = {1, 1, 1};
  std::vector<double> u_;  // 3 per node
  std::vector<double> k_, eps_;
  std::vector<std::uint8_t> mask_;
  std::size_t count_ = 0;
  bool has_k_ = false;
  double Vref_ = 1, V_ = 1;
};

}  // namespace dpiflow::dem
