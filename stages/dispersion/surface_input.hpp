// The surface upstream(s) of a dispersion task, evaluated only through stages/surface/surface_eval.hpp.
//
// Stage I scatter: a surface result whose responses carry the fit's residual scale (`rmse`, `n`, `p`, as the
// surface stage stores its FitResult) gets `draws` redrawn surface sets. In redraw j every response's model
// becomes "(model) + dispersion_shift" with dispersion_shift ~ Normal(0, rmse * sqrt(p / n)), the
// design-averaged standard error of the fitted mean (the leverages sum to p), drawn independently per
// response, per surface and per redraw from std::mt19937_64(seed) (Box-Muller on its 53-bit uniforms, so the
// draws are the same on every platform). SurfaceSet keeps the redrawn fractions consistent. Without those
// fields the intervals are over carriers only, and a note says so.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/stage.hpp"
#include "stages/dispersion/dispersion_run.hpp"

namespace dpiflow::dispersion {

SurfaceRealisations read_surfaces(const std::vector<const UpstreamInput*>& surfaces, int draws,
                                  std::uint64_t seed);

}  // namespace dpiflow::dispersion
