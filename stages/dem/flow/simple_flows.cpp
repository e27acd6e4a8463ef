#include "stages/dem/flow/simple_flows.hpp"

#include <algorithm>

namespace dpiflow::dem {

FlowSample UniformFlow::at(const Eigen::Vector3d& /*x*/, double /*t*/) const {
  FlowSample s;
  s.u = u_;
  return s;
}

FlowSample LinearShearFlow::at(const Eigen::Vector3d& x, double /*t*/) const {
  FlowSample s;
  const double y = (x - o_).dot(n_);
  s.u = u_ * std::clamp(y / delta_, 0.0, 1.0);
  return s;
}

}  // namespace dpiflow::dem
