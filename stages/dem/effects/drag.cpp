#include "stages/dem/effects/drag.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace dpiflow::dem {

double drag_coefficient(DragModel m, double re) {
  if (m == DragModel::DiFelice) {
    const double c = 0.63 + 4.8 / std::sqrt(re);
    return c * c;
  }
  return re < 1000 ? 24.0 / re * (1 + 0.15 * std::pow(re, 0.687)) : 0.44;
}

double cunningham_factor(double diameter, double mean_free_path) {
  const double kn = 2 * mean_free_path / diameter;
  return 1 + kn * (1.257 + 0.4 * std::exp(-1.1 / kn));
}

Drag::Drag(std::shared_ptr<const FlowField> flow, DragModel model, bool cunningham, double mean_free_path)
    : flow_(std::move(flow)), model_(model), cunningham_(cunningham), lambda_(mean_free_path) {}

Vec3 Drag::force(double d, const Vec3& u, const Vec3& v) const {
  const Vec3 slip = u - v;
  const double s = slip.norm();
  if (s <= 0) return Vec3::Zero();
  const double re = flow_->rho_f * d * s / flow_->mu_f;
  double f = 0.5 * drag_coefficient(model_, re) * flow_->rho_f * std::numbers::pi * d * d / 4 * s;
  if (cunningham_) f /= cunningham_factor(d, lambda_);
  return f * slip;
}

void Drag::apply(Particles& p, double t) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i]) continue;
    const FlowSample s = flow_->at(p.x[i], t);
    if (!s.fluid) continue;
    p.f[i] += force(2 * p.radius[i], s.u, p.v[i]);
  }
}

std::unique_ptr<BodyForce> make_drag(const BodyForceOptions& o) {
  if (!o.flow) throw std::invalid_argument("effect 'drag' needs a flow field (scene key `flow`)");
  DragModel m;
  if (o.drag_model == "di_felice")
    m = DragModel::DiFelice;
  else if (o.drag_model == "schiller_naumann")
    m = DragModel::SchillerNaumann;
  else
    throw std::invalid_argument("unknown drag model '" + o.drag_model + "' (di_felice or schiller_naumann)");
  return std::make_unique<Drag>(o.flow, m, o.cunningham, o.mean_free_path);
}

}  // namespace dpiflow::dem
