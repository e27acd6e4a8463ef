// The `dispersion` stage declaration: parameters, tables, views, and the run that reads the upstream tasks.
#include <cstdint>

#include "engine/core/param_spec.hpp"
#include "stages/dispersion/dispersion_run.hpp"
#include "stages/dispersion/inhaler_input.hpp"
#include "stages/dispersion/register.hpp"
#include "stages/dispersion/surface_input.hpp"

namespace dpiflow {
namespace {

using dispersion::carrier_columns;
using dispersion::result_columns;

using namespace dpiflow::param;

std::vector<ColumnSpec> columns(const std::vector<std::string>& names,
                                const std::vector<std::string>& integers,
                                const std::vector<std::string>& texts) {
  std::vector<ColumnSpec> out;
  for (const auto& n : names) {
    ColumnSpec c;
    c.name = n;
    c.type = ColumnType::Real;
    for (const auto& i : integers)
      if (i == n) c.type = ColumnType::Integer;
    for (const auto& t : texts)
      if (t == n) c.type = ColumnType::Text;
    out.push_back(c);
  }
  return out;
}

StageOutput run(const StageInput& in, StageContext& ctx) {
  const UpstreamInput* inhaler = nullptr;
  std::vector<const UpstreamInput*> surfaces;
  for (const auto& up : in.upstream) {
    if (up.stage == "inhaler" || up.tables.count("inhaler_collision")) {
      if (inhaler)
        throw StageError("dispersion: more than one inhaler upstream (" + inhaler->key.substr(0, 12) + ", " +
                         up.key.substr(0, 12) + "); use needs: [inhaler, surface] with match");
      inhaler = &up;
    } else if (up.stage == "surface" || (up.result.is_object() && up.result.contains("surfaces"))) {
      surfaces.push_back(&up);
    } else {
      throw StageError("dispersion: upstream '" + up.name + "' (stage " + up.stage +
                       ") is neither an inhaler task nor a surface task");
    }
  }
  if (!inhaler) throw StageError("dispersion: no inhaler upstream (needs: [inhaler, surface])");
  if (surfaces.empty()) throw StageError("dispersion: no surface upstream (needs: [inhaler, surface])");
  const auto settings = dispersion::settings_from_params(in.params);
  ctx.progress(0.0, "reading the collision log");
  const auto data = dispersion::read_inhaler(*inhaler);
  const auto banks = dispersion::read_surfaces(surfaces, settings.surface_draws, settings.seed);
  return dispersion::join_output(data, banks, settings, &ctx);
}

}  // namespace

void register_dispersion_stages(StageRegistry& registry) {
  StageSpec s;
  s.name = "dispersion";
  s.version = "1";
  s.doc =
      "Join an inhaler collision log with the stage I surfaces (paper Eq. 6): FPF_loaded, FPF_emitted, "
      "device deposition per carrier size and flow rate";
  s.params = {
      boolean("count_carrier_collisions", false,
              "also walk carrier-carrier collisions through the surfaces (the paper counts carrier-wall "
              "impacts only)"),
      num("load_exponent", "", "", 3.0, 0.0, 6.0,
          "drug load of a carrier ~ D^load_exponent, the weight of its mean (3: drug count ~ D^3 at a fixed "
          "drug:carrier volume ratio)"),
      integer("bootstrap_samples", 1000, 0.0, 100000.0,
              "bootstrap resamples for the confidence intervals (0: no intervals)"),
      num("confidence", "", "", 0.95, 0.5, 0.999, "confidence level of the intervals"),
      integer("seed", 1, 0.0, 9007199254740992.0, "seed of the bootstrap and surface redraws"),
      integer("surface_draws", 50, 0.0, 10000.0,
              "redraws of the surfaces from the stage I fit's residual scale, mixed into the bootstrap (0: "
              "carriers "
              "only)"),
  };

  TableSpec result;
  result.name = "dispersion_result";
  result.doc =
      "one row per dispersion task: load-weighted fractions of the loaded drug and bootstrap intervals";
  result.columns = columns(result_columns(),
                           {"n_carriers", "n_exited", "n_retained", "n_collisions", "n_out_of_domain",
                            "n_below_threshold", "n_diameter_extrapolated", "n_guarded", "bootstrap_samples"},
                           {"ci_source"});
  TableSpec carrier;
  carrier.name = "dispersion_carrier";
  carrier.doc =
      "per carrier balance, fractions of that carrier's load: fine + coarse + deposited + remaining = 1";
  carrier.columns = columns(carrier_columns(),
                            {"carrier", "n_impacts", "n_out_of_domain", "n_below_threshold", "exited"}, {});
  s.tables = {result, carrier};

  ViewSpec view;
  view.name = "dispersion";
  view.table = "dispersion_result";
  view.cost_columns = true;
  view.doc = "FPF_loaded, FPF_emitted, device deposition per carrier size and flow rate (paper Eq. 6)";
  ViewSpec cview;
  cview.name = "carrier_balance";
  cview.table = "dispersion_carrier";
  cview.doc = "each carrier's drug balance after its collision history";
  s.views = {view, cview};
  s.run = run;
  registry.add(std::move(s));
}

}  // namespace dpiflow
