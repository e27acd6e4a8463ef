#include "stages/dem/flow/swirl.hpp"

#include <algorithm>
#include <cmath>

namespace dpiflow::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kCmu75 = 0.16431676725154984;  // 0.09^0.75

// x^e, by repeated squaring when e is a small whole number (the default exponents are), std::pow otherwise.
inline double power(double x, double e) {
  const int n = static_cast<int>(e);
  if (n == e && n >= 0 && n <= 64) {
    double r = 1, b = x;
    for (int k = n; k > 0; k >>= 1) {
      if (k & 1) r *= b;
      b *= b;
    }
    return r;
  }
  return std::pow(x, e);
}
}  // namespace

std::string SwirlParams::validate() const {
  auto pos = [](double v) { return std::isfinite(v) && v > 0; };
  if (!pos(core_radius) || !pos(peak_ratio) || !pos(wall_layer) || !pos(top_layer) || !pos(jet_decay) ||
      !pos(jet_rise) || !pos(jet_width) || !pos(barrel_swirl_decay) || !pos(barrel_relax_length) ||
      !pos(barrel_profile_exponent) || !pos(mixing_length_chamber) || !pos(turbulence_wall_layer) ||
      !pos(mixing_length_barrel) || !pos(wall_flow_exponent) || !pos(top_flow_exponent) ||
      !pos(end_wall_layer))
    return "flow: lengths, angles, exponents and the peak ratio must be positive";
  if (!std::isfinite(jet_amplitude) || jet_amplitude < 0) return "flow.jet_amplitude must be >= 0";
  if (!std::isfinite(wall_through_flow)) return "flow.wall_through_flow must be finite";
  if (!(end_wall_through_flow >= 0 && end_wall_through_flow <= 1))
    return "flow.end_wall_through_flow must be in [0, 1]";
  if (grid_residual_swirl < 0 || grid_residual_swirl > 1) return "flow.grid_residual_swirl must be in [0, 1]";
  if (turbulence_intensity_chamber < 0 || turbulence_intensity_barrel < 0)
    return "flow turbulence intensities must be >= 0";
  return "";
}

SwirlFlow::SwirlFlow(const AerolizerParams& g, const SwirlParams& s, double V, double omega)
    : g_(g),
      s_(s),
      V_(V),
      Q_(flow_rate_from_inlet_velocity(g, V)),
      omega_(omega),
      grid_(g.chamber_height, g.grid_top(), g.barrel_radius, g.grid_hole_diameter, g.grid_pitch, kGridFace,
            kGridHole),
      capsule_(g.capsule_length, 0.5 * g.capsule_diameter, g.capsule_height, omega, g.capsule_phase,
               kCapsule) {
  const double rpk = 1.1209 * s.core_radius;
  K_ = s.peak_ratio * rpk / (1.0 - std::exp(-(rpk * rpk) / (s.core_radius * s.core_radius)));
  const double n = s.top_flow_exponent, m = s.wall_flow_exponent;
  const double zs = std::pow(1.0 / (n + 1.0), 1.0 / n);
  b_max_ = zs * (1.0 - std::pow(zs, n));
  A_ = -s.wall_through_flow * g.chamber_radius / (g.chamber_height * m * b_max_);
  const double s0 = 2.0 - std::sqrt(2.0);
  jet_c_ = 1.0 / ((2 * s0 - s0 * s0) * std::exp(-s0));
  jet_norm_ = 1.0;
  double mx = 0;
  for (int i = 0; i <= 2000; ++i) mx = std::max(mx, jet_shape(2 * kPi * i / 2000.0, nullptr));
  jet_norm_ = mx > 0 ? 1.0 / mx : 1.0;
  jet_g_.resize(kJetTable + 1);
  for (int i = 0; i <= kJetTable; ++i) {
    jet_g_[i] = jet_shape(2 * kPi * i / kJetTable, nullptr);
  }
  {
    const double S = g.chamber_height / s.end_wall_layer;
    ew_norm_ = 1.0 / (1.0 - (1.0 + S) * std::exp(-S));
  }
  voidage_ = grid_.voidage();
  const double Ub = Q_ / (kPi * g.barrel_radius * g.barrel_radius);
  k_chamber_ = 1.5 * std::pow(s.turbulence_intensity_chamber * V, 2);
  k_barrel_ = 1.5 * std::pow(s.turbulence_intensity_barrel * Ub, 2);
  eps_chamber_ = kCmu75 * std::pow(k_chamber_, 1.5) / s.mixing_length_chamber;
  eps_barrel_ = kCmu75 * std::pow(k_barrel_, 1.5) / s.mixing_length_barrel;
}

double SwirlFlow::through_F(double z, double* dF) const {
  const double Hc = g_.chamber_height, f = s_.end_wall_through_flow, d = s_.end_wall_layer;
  const double sv = (Hc - z) / d, e = std::exp(-sv);
  // end-wall share: Phi(z) = N ((1 + s) e^-s - (1 + S) e^-S), S = Hc / d, so that Phi(0) = 0, Phi(Hc) = 1 and
  // Phi' = N s e^-s / d
  const double S = Hc / d;
  const double phi = ew_norm_ * ((1.0 + sv) * e - (1.0 + S) * std::exp(-S));
  if (dF) *dF = (1 - f) / Hc + f * ew_norm_ * sv * e / d;
  return (1 - f) * z / Hc + f * phi;
}

double SwirlFlow::vortex_u_theta(double rho) const {
  const double rc2 = s_.core_radius * s_.core_radius;
  const double q = rho * rho / rc2;
  if (q < 1e-8) return V_ * K_ * rho / rc2;
  return V_ * K_ * (-std::expm1(-q)) / rho;
}

// Periodic angular shape of one slot's jet: sum over turns of exp(-phi/decay) (1 - exp(-phi/rise));
// continuous.
double SwirlFlow::jet_shape(double d, double* deriv) const {
  const double a = 1.0 / s_.jet_decay, b = a + 1.0 / s_.jet_rise;
  const double qa = 1.0 / (1.0 - std::exp(-2 * kPi * a)), qb = 1.0 / (1.0 - std::exp(-2 * kPi * b));
  const double ea = std::exp(-a * d) * qa, eb = std::exp(-b * d) * qb;
  if (deriv) *deriv = jet_norm_ * (-a * ea + b * eb);
  return jet_norm_ * (ea - eb);
}

void SwirlFlow::jet(double theta, double rho, double z, double& ut, double& ur) const {
  ut = ur = 0;
  if (s_.jet_amplitude <= 0) return;
  const double sr = (g_.chamber_radius - rho) / s_.jet_width;
  if (sr > 10) return;
  const double es = std::exp(-sr);
  const double F = jet_c_ * sr * sr * es, dF = jet_c_ * (2 * sr - sr * sr) * es;
  const double hs = g_.slot_height;
  const double over = std::max(0.0, z - hs) / hs;
  const double H = std::tanh(z / s_.wall_layer) * std::exp(-over * over) *
                   std::tanh((g_.chamber_height - z) / s_.top_layer);
  for (int i = 0; i < 2; ++i) {
    double d = theta - (i == 0 ? 0.0 : kPi);
    if (d < 0) d += 2 * kPi;
    if (d < 0) d += 2 * kPi;
    double dG;
    const double G = jet_shape(d, &dG);  // exact, so that u_r and u_theta stay divergence-free
    ut += V_ * s_.jet_amplitude * G * H * dF;
    ur += V_ * s_.jet_amplitude * s_.jet_width / std::max(rho, 1e-12) * dG * F * H;
  }
}

FlowSample SwirlFlow::at(const Eigen::Vector3d& x, double t) const {
  FlowSample out;
  const double rho = std::sqrt(x.x() * x.x() + x.y() * x.y());
  const double z = x.z();
  const double Hc = g_.chamber_height, Rc = g_.chamber_radius, Rb = g_.barrel_radius;
  const double c = rho > 1e-15 ? x.x() / rho : 1.0, sn = rho > 1e-15 ? x.y() / rho : 0.0;
  double ur = 0, ut = 0, uz = 0;
  if (z >= 0 && z < Hc && rho <= Rc) {
    // swirl with wall layers
    const double W = std::tanh((Rc - rho) / s_.wall_layer) * std::tanh(z / s_.wall_layer) *
                     std::tanh((Hc - z) / s_.top_layer);
    ut = vortex_u_theta(rho) * W;
    if (s_.jet_amplitude > 0) {
      double jt, jr;
      jet(std::atan2(x.y(), x.x()), rho, z, jt, jr);
      ut += jt;
      ur += jr;
    }
    // through-flow
    double dF;
    const double F = through_F(z, &dF);
    if (rho < Rb) {
      uz += Q_ * F / (kPi * Rb * Rb);
      ur += -Q_ * rho * dF / (2 * kPi * Rb * Rb);
    } else {
      ur += -Q_ * dF / (2 * kPi * rho);
    }
    // closed near-wall circulation
    if (A_ != 0) {
      const double xr = rho / Rc, zeta = z / Hc;
      const double m = s_.wall_flow_exponent, n = s_.top_flow_exponent;
      const double xm = power(xr, m), zn = power(zeta, n);
      const double b = zeta * (1 - zn), db = 1 - (n + 1) * zn;
      uz += A_ * V_ * (Hc / Rc) * (2 - (m + 2) * xm) * b;
      ur += -A_ * V_ * xr * (1 - xm) * db;
    }
    const double wk = std::tanh(std::min({Rc - rho, z, Hc - z}) / s_.turbulence_wall_layer);
    out.k = k_chamber_ * wk * wk;
    out.epsilon = eps_chamber_ * wk * wk * wk;
    WallContact wc;
    if (std::abs(z - g_.capsule_height) < 0.5 * g_.capsule_diameter && capsule_.nearest(x, 0, 0, t, wc) &&
        wc.gap < 0) {
      out.fluid = false;
      out.u = Eigen::Vector3d(-omega_ * x.y(), omega_ * x.x(), 0);
      return out;
    }
  } else if (z >= Hc && z <= g_.grid_top() && rho <= Rb) {
    if (!grid_.in_hole(x.x(), x.y())) {
      out.fluid = false;
      return out;
    }
    uz = Q_ / (kPi * Rb * Rb * voidage_);
    ut = s_.grid_residual_swirl * vortex_u_theta(rho) * std::tanh((Rb - rho) / s_.wall_layer);
    out.k = k_barrel_;
    out.epsilon = eps_barrel_;
  } else if (z > g_.grid_top() && rho <= Rb) {
    const double dz = z - g_.grid_top();
    const double L = s_.barrel_relax_length, N = s_.barrel_profile_exponent;
    const double e = std::exp(-dz / L);
    const double xr = rho / Rb, xN = power(xr, N);
    const double cp = (N + 2) / N, ca = 1.0 / (2.0 * (0.25 - 1.0 / (N + 4)));
    const double Pp = cp * (1 - xN), Pa = ca * xr * xr * (1 - xN);
    const double Sp = cp * (xr * xr - 2 * xr * xr * xN / (N + 2));
    const double Sa = ca * (0.5 * xr * xr * xr * xr - 2 * xr * xr * xr * xr * xN / (N + 4));
    const double Ub = Q_ / (kPi * Rb * Rb);
    uz = Ub * (Pp + (Pa - Pp) * e);
    ur = rho > 1e-12 ? Q_ / (2 * kPi * rho * L) * (Sa - Sp) * e : 0.0;
    ut = s_.grid_residual_swirl * vortex_u_theta(rho) * std::exp(-dz / s_.barrel_swirl_decay) *
         std::tanh((Rb - rho) / s_.wall_layer);
    const double wk = std::tanh((Rb - rho) / s_.turbulence_wall_layer);
    out.k = k_barrel_ * wk * wk;
    out.epsilon = eps_barrel_ * wk * wk * wk;
  } else {
    out.fluid = false;
    return out;
  }
  out.u = Eigen::Vector3d(ur * c - ut * sn, ur * sn + ut * c, uz);
  return out;
}

}  // namespace dpiflow::dem
