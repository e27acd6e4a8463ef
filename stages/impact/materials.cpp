#include "stages/impact/materials.hpp"

namespace dpiflow::impact {

Json material_presets() {
  // Source tags as in docs/physics-stage1.md: density and Hamaker [seed]; lactose E [lit: Perkins et al.
  // 2007]; other moduli, Poisson ratios, friction, rolling friction and damping [choice].
  auto mat = [](double rho, double hamaker, double e, double nu) {
    return Json{{"density", rho}, {"hamaker", hamaker},   {"youngs_modulus", e},
                {"poisson", nu},  {"friction", 0.3},      {"rolling_friction", 0.01},
                {"damping", 0.3}, {"surface_energy", 0.0}};
  };
  Json m = Json::object();
  m["lactose"] = mat(1590, 1.59e-19, 3.45e9, 0.3);
  m["mannitol"] = mat(1490, 1.2e-19, 3.45e9, 0.3);
  m["wall"] = mat(1000, 6.0e-20, 2.5e9, 0.35);
  m["polystyrene"] = mat(1050, 1.0e-19, 3.2e9, 0.34);
  m["salbutamol"] = mat(1300, 1.2e-19, 3.45e9, 0.3);
  return m;
}

}  // namespace dpiflow::impact
