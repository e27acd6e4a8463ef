#include "stages/dispersion/join.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/core/stage.hpp"
#include "stages/dispersion/compensated_sum.hpp"

namespace dpiflow::dispersion {
namespace {

double clamp01(double x) {
  return std::clamp(x, 0.0, 1.0);
}

}  // namespace

Fractions guard_fractions(const Fractions& in, bool* adjusted) {
  if (!std::isfinite(in.fpf_loaded) || !std::isfinite(in.rpf_loaded) || !std::isfinite(in.dpf_loaded) ||
      !std::isfinite(in.aerosol_fraction))
    throw StageError("dispersion: a surface returned a non-finite fraction (fpf " +
                     std::to_string(in.fpf_loaded) + ", rpf " + std::to_string(in.rpf_loaded) + ", dpf " +
                     std::to_string(in.dpf_loaded) + ", aerosol " + std::to_string(in.aerosol_fraction) +
                     ")");
  Fractions f = in;
  f.aerosol_fraction = clamp01(f.aerosol_fraction);
  f.dpf_loaded = clamp01(f.dpf_loaded);
  f.rpf_loaded = clamp01(f.rpf_loaded);
  const double released = f.aerosol_fraction + f.dpf_loaded;
  if (released > 1.0) {  // aerosol and deposit alone exceed the load: scale them down, nothing remains
    f.aerosol_fraction /= released;
    f.dpf_loaded /= released;
  }
  f.rpf_loaded = std::max(0.0, 1.0 - f.aerosol_fraction - f.dpf_loaded);
  f.fpf_loaded = std::min(clamp01(f.fpf_loaded), f.aerosol_fraction);
  if (adjusted) {
    const double tol = 1e-9;
    *adjusted = std::abs(f.aerosol_fraction - in.aerosol_fraction) > tol ||
                std::abs(f.dpf_loaded - in.dpf_loaded) > tol ||
                std::abs(f.rpf_loaded - in.rpf_loaded) > tol || std::abs(f.fpf_loaded - in.fpf_loaded) > tol;
  }
  return f;
}

CarrierBalance walk_carrier(const CarrierHistory& carrier, const FractionFn& fractions,
                            const JoinOptions& options) {
  CarrierBalance b;
  b.id = carrier.id;
  b.diameter_m = carrier.diameter_m;
  b.weight = options.load_exponent == 0
                 ? 1.0
                 : std::pow(carrier.diameter_m * 1e6, options.load_exponent);  // D in um
  b.exited = !carrier.retained;

  std::vector<const Collision*> order;
  order.reserve(carrier.collisions.size());
  for (const auto& c : carrier.collisions)
    if (c.wall || options.count_carrier_collisions) order.push_back(&c);
  std::stable_sort(order.begin(), order.end(), [](const Collision* a, const Collision* c) {
    return a->t_s != c->t_s ? a->t_s < c->t_s : a->k < c->k;
  });

  CompensatedSum fine, coarse, deposited;
  double r = 1.0;  // R_k: drug on the carrier before the k-th collision
  for (const Collision* c : order) {
    bool adjusted = false;
    const Fractions f = guard_fractions(fractions(c->v_m_s, c->theta_deg, carrier.diameter_m), &adjusted);
    ++b.n_impacts;
    if (f.outside_domain) ++b.n_out_of_domain;
    if (f.below_threshold) ++b.n_below_threshold;
    if (adjusted) ++b.n_guarded;
    fine += r * f.fpf_loaded;
    coarse += r * (f.aerosol_fraction - f.fpf_loaded);
    deposited += r * f.dpf_loaded;
    r *= f.rpf_loaded;  // rpf in [0, 1]: R stays finite, non-negative, non-increasing (may become denormal or
                        // 0)
  }
  b.fine = fine.value();
  b.coarse = coarse.value();
  b.deposited = deposited.value();
  b.remaining = r;
  return b;
}

Summary summarize(const std::vector<CarrierBalance>& carriers, const std::vector<std::size_t>* sample) {
  Summary s;
  CompensatedSum w, fine, coarse, dep, exit, retained;
  const std::size_t n = sample ? sample->size() : carriers.size();
  for (std::size_t i = 0; i < n; ++i) {
    const CarrierBalance& c = carriers[sample ? (*sample)[i] : i];
    ++s.n_carriers;
    s.n_collisions += c.n_impacts;
    s.n_out_of_domain += c.n_out_of_domain;
    s.n_below_threshold += c.n_below_threshold;
    s.n_guarded += c.n_guarded;
    w += c.weight;
    fine += c.weight * c.fine;
    coarse += c.weight * c.coarse;
    dep += c.weight * c.deposited;
    if (c.exited) {
      ++s.n_exited;
      exit += c.weight * c.remaining;
    } else {
      ++s.n_retained;
      retained += c.weight * c.remaining;
    }
  }
  const double total = w.value();
  if (!(total > 0)) return s;
  s.fpf_loaded = fine.value() / total;
  s.coarse_aerosol = coarse.value() / total;
  s.device_deposition = dep.value() / total;
  s.on_carriers_exit = exit.value() / total;
  s.on_carriers_retained = retained.value() / total;
  // emitted = loaded - device deposition - on retained carriers = fine + coarse + on exiting carriers
  CompensatedSum emitted;
  emitted += s.fpf_loaded;
  emitted += s.coarse_aerosol;
  emitted += s.on_carriers_exit;
  s.emitted = emitted.value();
  if (s.emitted > 0) s.fpf_emitted = s.fpf_loaded / s.emitted;
  return s;
}

}  // namespace dpiflow::dispersion
