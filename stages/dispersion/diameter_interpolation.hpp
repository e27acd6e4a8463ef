// Fractions for a carrier of any diameter from the surfaces fitted at a few diameters.
//
// A diameter equal to a surface's (relative difference < 1e-6) uses that surface. A diameter between the two
// nearest surfaces D_lo < D < D_hi uses the linear interpolation F = (1 - w) F_lo + w F_hi, w = (D - D_lo) /
// (D_hi - D_lo), of every fraction (a convex combination of consistent fractions is consistent). A diameter
// outside the fitted diameters uses the nearest surface and is reported as extrapolated. outside_domain and
// below_threshold are set if any surface that contributes with a non-zero weight sets them.
#pragma once
#include <functional>
#include <vector>

#include "stages/surface/surface_eval.hpp"

namespace dpiflow::dispersion {

class DiameterInterpolation {
 public:
  using Eval = std::function<surface::Fractions(double v_m_s, double theta_deg)>;
  void add(double diameter_m, Eval eval);  // any order; a duplicate diameter throws StageError
  bool empty() const { return sets_.empty(); }
  std::size_t size() const { return sets_.size(); }
  double min_diameter() const;
  double max_diameter() const;
  std::vector<double> diameters() const;
  // *extrapolated (optional) is set if the diameter is outside [min_diameter, max_diameter] beyond the
  // tolerance.
  surface::Fractions eval(double v_m_s, double theta_deg, double diameter_m,
                          bool* extrapolated = nullptr) const;

 private:
  struct Entry {
    double diameter_m;
    Eval eval;
  };
  std::vector<Entry> sets_;  // sorted by diameter
};

}  // namespace dpiflow::dispersion
