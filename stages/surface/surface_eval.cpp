#include "stages/surface/surface_eval.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "engine/core/stage.hpp"
#include "stages/surface/expression.hpp"

namespace dpiflow::surface {

namespace {
const char* const kResponses[] = {"fpf_loaded", "rpf_loaded", "dpf_loaded", "aerosol_fraction"};
enum Source { kVelocity, kAngle, kDiameter };

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}
}  // namespace

struct SurfaceSet::Impl {
  struct One {
    Expression expr;
    std::vector<double> coef;
  };
  std::vector<One> s;           // in kResponses order
  std::vector<Source> sources;  // per expression variable
  double diameter = 0, threshold = 0;
  bool refuse = false;
  double vlo = -std::numeric_limits<double>::infinity(), vhi = std::numeric_limits<double>::infinity();
  double tlo = -std::numeric_limits<double>::infinity(), thi = std::numeric_limits<double>::infinity();
  double dlo = -std::numeric_limits<double>::infinity(), dhi = std::numeric_limits<double>::infinity();

  double value(std::size_t k, double v, double th) const {
    std::vector<double> x(sources.size());
    for (std::size_t i = 0; i < sources.size(); ++i)
      x[i] = sources[i] == kVelocity ? v : sources[i] == kAngle ? th : std::clamp(diameter * 1e6, dlo, dhi);
    return s[k].expr.eval<double>(x.data(), s[k].coef.data());
  }
};

SurfaceSet::SurfaceSet() : impl_(std::make_unique<Impl>()) {}
SurfaceSet::~SurfaceSet() = default;
SurfaceSet::SurfaceSet(SurfaceSet&&) noexcept = default;
SurfaceSet& SurfaceSet::operator=(SurfaceSet&&) noexcept = default;
SurfaceSet::SurfaceSet(const SurfaceSet& o) : impl_(std::make_unique<Impl>(*o.impl_)) {}

SurfaceSet SurfaceSet::from_json(const Json& r) {
  auto bad = [](const std::string& m) { return StageError("surface result: " + m); };
  if (!r.is_object()) throw bad("not a JSON object");
  if (!r.contains("surfaces") || !r["surfaces"].is_object()) throw bad("missing object 'surfaces'");
  SurfaceSet set;
  Impl& im = *set.impl_;
  if (r.contains("carrier_diameter") && r["carrier_diameter"].is_number())
    im.diameter = r["carrier_diameter"].get<double>();
  if (r.contains("threshold_velocity")) {
    if (!r["threshold_velocity"].is_number() || !(r["threshold_velocity"].get<double>() >= 0))
      throw bad("'threshold_velocity' must be a number >= 0");
    im.threshold = r["threshold_velocity"].get<double>();
  }
  std::string ood = r.value("out_of_domain", std::string("clamp"));
  if (ood != "clamp" && ood != "refuse")
    throw bad("'out_of_domain' must be clamp or refuse, not '" + ood + "'");
  im.refuse = ood == "refuse";
  Json vars = r.contains("variables") && r["variables"].is_object()
                  ? r["variables"]
                  : Json{{"v", "velocity_m_s"}, {"theta", "angle_deg"}, {"D", "carrier_diameter_um"}};
  std::vector<std::string> names;
  for (auto it = vars.begin(); it != vars.end(); ++it) {
    if (!it.value().is_string()) throw bad("variables." + it.key() + " must be a column name");
    std::string col = it.value().get<std::string>();
    Source src;
    if (col == "velocity_m_s")
      src = kVelocity;
    else if (col == "angle_deg")
      src = kAngle;
    else if (col == "carrier_diameter_um")
      src = kDiameter;
    else
      throw bad("variables." + it.key() + " = '" + col +
                "': evaluation knows velocity_m_s, angle_deg and carrier_diameter_um only");
    names.push_back(it.key());
    im.sources.push_back(src);
  }
  for (const char* resp : kResponses) {
    if (!r["surfaces"].contains(resp)) throw bad(std::string("no surface for '") + resp + "'");
    const Json& s = r["surfaces"][resp];
    if (!s.is_object() || !s.contains("model") || !s["model"].is_string() || !s.contains("coefficients") ||
        !s["coefficients"].is_object())
      throw bad(std::string("surfaces.") + resp + " needs 'model' (string) and 'coefficients' (object)");
    Impl::One one;
    try {
      one.expr = Expression::parse(s["model"].get<std::string>(), names);
    } catch (const ExpressionError& e) {
      throw bad(std::string("surfaces.") + resp + ".model: " + e.what());
    }
    for (const auto& c : one.expr.coefficients()) {
      if (!s["coefficients"].contains(c) || !s["coefficients"][c].is_number())
        throw bad(std::string("surfaces.") + resp + ": coefficient '" + c + "' missing or not a number");
      double v = s["coefficients"][c].get<double>();
      if (!std::isfinite(v))
        throw bad(std::string("surfaces.") + resp + ": coefficient '" + c + "' is not finite");
      one.coef.push_back(v);
    }
    if (s.contains("domain") && s["domain"].is_object())
      for (auto it = s["domain"].begin(); it != s["domain"].end(); ++it) {
        auto pos = std::find(names.begin(), names.end(), it.key());
        if (pos == names.end() || !it.value().is_array() || it.value().size() != 2) continue;
        double lo = it.value()[0].get<double>(), hi = it.value()[1].get<double>();
        Source src = im.sources[std::size_t(pos - names.begin())];
        double& l = src == kVelocity ? im.vlo : src == kAngle ? im.tlo : im.dlo;
        double& h = src == kVelocity ? im.vhi : src == kAngle ? im.thi : im.dhi;
        l = std::max(l, lo);
        h = std::min(h, hi);
      }
    im.s.push_back(std::move(one));
  }
  if (im.vlo > im.vhi || im.tlo > im.thi) throw bad("the surfaces' domains do not overlap");
  return set;
}

Fractions SurfaceSet::eval_raw(double v, double th) const {
  Fractions f;
  f.fpf_loaded = impl_->value(0, v, th);
  f.rpf_loaded = impl_->value(1, v, th);
  f.dpf_loaded = impl_->value(2, v, th);
  f.aerosol_fraction = impl_->value(3, v, th);
  f.outside_domain = v < impl_->vlo || v > impl_->vhi || th < impl_->tlo || th > impl_->thi;
  return f;
}

Fractions SurfaceSet::eval(double v, double th) const {
  const Impl& im = *impl_;
  if (!std::isfinite(v) || !std::isfinite(th))
    throw StageError("surface eval: non-finite impact (v = " + num(v) + " m/s, theta = " + num(th) + " deg)");
  v = std::fabs(v);
  Fractions f;
  if (v < im.threshold) {
    f.below_threshold = true;
    return f;  // nothing released: rpf = 1
  }
  bool outside = v < im.vlo || v > im.vhi || th < im.tlo || th > im.thi;
  if (outside && im.refuse) {
    std::ostringstream os;
    os << "surface eval: (v = " << num(v) << " m/s, theta = " << num(th)
       << " deg) is outside the fitted domain v in [" << num(im.vlo) << ", " << num(im.vhi)
       << "] m/s, theta in [" << num(im.tlo) << ", " << num(im.thi) << "] deg (out_of_domain: refuse)";
    throw StageError(os.str());
  }
  double vc = std::clamp(v, im.vlo, im.vhi), tc = std::clamp(th, im.tlo, im.thi);
  Fractions raw = eval_raw(vc, tc);
  auto c01 = [](double x) { return std::isfinite(x) ? std::clamp(x, 0.0, 1.0) : 0.0; };
  double af = c01(raw.aerosol_fraction), rp = c01(raw.rpf_loaded), dp = c01(raw.dpf_loaded);
  double sum = af + rp + dp;
  if (!(sum > 0)) {
    af = 0, dp = 0, rp = 1;
  } else {
    af /= sum, rp /= sum, dp /= sum;
  }
  double fp = std::min(c01(raw.fpf_loaded), af);
  // Below the sampled velocities: release ramps linearly from the threshold (nothing) to the lowest sampled
  // speed.
  if (v < im.vlo && im.vlo > im.threshold) {
    double k = std::clamp((v - im.threshold) / (im.vlo - im.threshold), 0.0, 1.0);
    af *= k, dp *= k, fp *= k;
    rp = 1 - af - dp;
  }
  f.fpf_loaded = fp;
  f.aerosol_fraction = af;
  f.dpf_loaded = dp;
  f.rpf_loaded = std::clamp(1 - af - dp, 0.0, 1.0);
  f.outside_domain = outside;
  return f;
}

double SurfaceSet::carrier_diameter() const {
  return impl_->diameter;
}
double SurfaceSet::threshold_velocity() const {
  return impl_->threshold;
}
double SurfaceSet::v_min() const {
  return impl_->vlo;
}
double SurfaceSet::v_max() const {
  return impl_->vhi;
}
double SurfaceSet::theta_min() const {
  return impl_->tlo;
}
double SurfaceSet::theta_max() const {
  return impl_->thi;
}

}  // namespace dpiflow::surface
