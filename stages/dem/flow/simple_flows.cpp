#include "stages/dem/flow/simple_flows.hpp"

namespace dpiflow::dem {

FlowSample UniformFlow::at(const Eigen::Vector3d& /*x*/, double /*t*/) const {
  FlowSample s;
  s.u = u_;
  return s;
}

FlowSample LinearShearFlow::at(const Eigen::Vector3d& x, double /*t*/) const {
  FlowSample s;
  s.u = u_ * profile(x.data());
  return s;
}

}  // namespace dpiflow::dem
