// Small fake stages for the workflow tests: an impact-like stage with a prerequisite, a fan-in stage, an
// inhaler-like stage and a pairing stage. They declare schemas only; nothing runs.
#pragma once
#include <numbers>
#include <string>

#include "engine/core/param_spec.hpp"
#include "engine/core/registry.hpp"
#include "engine/workflow.hpp"

namespace fake {

using namespace dpiflow;

inline ParamSpec P(std::string path, ParamType type, std::string unit, std::string display, Json def,
                   std::optional<double> min = std::nullopt, std::optional<double> max = std::nullopt,
                   std::vector<std::string> choices = {}) {
  return make_param(std::move(path), type, std::move(def), "test parameter", std::move(unit),
                    std::move(display), {min, max}, std::move(choices));
}

inline StageOutput no_run(const StageInput&, StageContext&) {
  return {};
}

struct Versions {
  std::string coating = "1", impact = "1", surface = "1", inhaler = "1", dispersion = "1";
};

inline void register_fakes(StageRegistry& r, const Versions& v = {}) {
  using T = ParamType;
  const double pi = std::numbers::pi;
  {
    StageSpec s;
    s.name = "coating";
    s.version = v.coating;
    s.params = {P("carrier.diameter", T::Number, "m", "um", nullptr, 1e-6, 1e-3),
                P("carrier.density", T::Number, "kg/m^3", "", 1500, 100, 1e4),
                P("drug.diameter", T::Number, "m", "um", "2 um", 1e-7, 1e-4),
                P("drug_count", T::Integer, "", "", 1000, 1, 1e7)};
    s.run = no_run;
    r.add(std::move(s));
  }
  {
    StageSpec s;
    s.name = "impact";
    s.version = v.impact;
    s.params = {P("carrier.diameter", T::Number, "m", "um", nullptr, 1e-6, 1e-3),
                P("carrier.density", T::Number, "kg/m^3", "", 1500, 100, 1e4),
                P("carrier.youngs_modulus", T::Number, "Pa", "GPa", "3 GPa", 1e6, 1e12),
                P("drug.diameter", T::Number, "m", "um", "2 um", 1e-7, 1e-4),
                P("drug_count", T::Integer, "", "", 1000, 1, 1e7),
                P("velocity", T::Number, "m/s", "m/s", nullptr, 0, 60),
                P("angle", T::Number, "rad", "deg", "90 deg", 0, pi / 2),
                P("orientation", T::Integer, "", "", 0, 0, 3),
                P("contact", T::String, "", "", "hertz", std::nullopt, std::nullopt, {"hertz", "jkr", "dmt"}),
                P("adhesion", T::Bool, "", "", true),
                P("series_times", T::NumberList, "s", "us", Json::array()),
                P("seed", T::Integer, "", "", 1)};
    s.presets = {{"materials",
                  {{"lactose", {{"density", "1590 kg/m^3"}, {"youngs_modulus", "4 GPa"}}},
                   {"mannitol", {{"density", 1490}}}}}};
    s.prerequisite = Prerequisite{
        "coating", [](const Json& p) {
          return Json{
              {"carrier", {{"diameter", p["carrier"]["diameter"]}, {"density", p["carrier"]["density"]}}},
              {"drug", p["drug"]},
              {"drug_count", p["drug_count"]}};
        }};
    s.check = [](const Json& p, std::vector<Diagnostic>& probs) {
      if (p["velocity"].get<double>() > 50 && p["angle"].get<double>() < 0.1)
        probs.push_back({"", 0, 0, "velocity", "grazing impacts above 50 m/s are not supported"});
    };
    s.run = no_run;
    r.add(std::move(s));
  }
  {
    StageSpec s;
    s.name = "surface";
    s.version = v.surface;
    s.params = {P("model", T::String, "", "", "a + b*v + c*theta + d*v^2 + e*theta^2")};
    s.run = no_run;
    r.add(std::move(s));
  }
  {
    StageSpec s;
    s.name = "inhaler";
    s.version = v.inhaler;
    s.params = {P("carrier.diameter", T::Number, "m", "um", nullptr, 1e-6, 1e-3),
                P("inlet_velocity", T::Number, "m/s", "", 40, 1, 200),
                P("flow_rate", T::Number, "m^3/s", "L/min", "60 L/min", 0, 1),
                P("seed", T::Integer, "", "", 1)};
    s.run = no_run;
    r.add(std::move(s));
  }
  {
    StageSpec s;
    s.name = "dispersion";
    s.version = v.dispersion;
    s.params = {P("bins", T::Integer, "", "", 10, 1, 1000)};
    s.run = no_run;
    r.add(std::move(s));
  }
  {
    StageSpec s;
    s.name = "open";
    s.version = "1";
    s.open_params = true;
    s.params = {P("command", T::StringList, "", "", nullptr)};
    s.run = no_run;
    r.add(std::move(s));
  }
}

inline StageRegistry registry(const Versions& v = {}) {
  StageRegistry r;
  register_fakes(r, v);
  return r;
}

inline Workflow parse(const std::string& yaml, const Versions& v = {}) {
  auto r = registry(v);
  return parse_workflow(yaml, "/tmp/wf/test.yaml", r);
}

// Every problem of a workflow that must fail ("" if it parsed).
inline std::vector<Diagnostic> problems(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const InputError& e) {
    return e.diagnostics();
  }
  return {};
}

inline std::vector<const TaskSpec*> tasks_named(const Workflow& w, const std::string& name) {
  std::vector<const TaskSpec*> out;
  for (const auto& t : w.tasks)
    if (t.name == name) out.push_back(&t);
  return out;
}

}  // namespace fake
