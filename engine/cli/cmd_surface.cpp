// `dpiflow surface eval --store PATH KEY --at v=10,theta=45 ...`: evaluate a stored set of response surfaces
// (the result of one `surface` task) exactly as the dispersion stage does (stages/surface/surface_eval.hpp).
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "engine/cli/commands.hpp"
#include "engine/cli/store_option.hpp"
#include "engine/core/diagnostic.hpp"
#include "engine/core/stage.hpp"
#include "stages/surface/surface_eval.hpp"
#include "store/query.hpp"

namespace dpiflow::cli {
namespace {

struct EvalArgs {
  std::string key, format = "table";
  std::vector<std::string> at;
};

// "v=10,theta=45" -> (10, 45). v in m/s, theta in deg (90 = normal impact).
std::pair<double, double> parse_at(const std::string& s) {
  double v = NAN, th = NAN;
  std::istringstream is(s);
  std::string part;
  while (std::getline(is, part, ',')) {
    auto eq = part.find('=');
    auto bad = [&](const std::string& why) {
      return InputError(
          {Diagnostic{"", 0, 0, "--at", "'" + s + "': " + why + " (expected v=M_PER_S,theta=DEG)"}});
    };
    if (eq == std::string::npos) throw bad("'" + part + "' has no '='");
    std::string name = part.substr(0, eq), val = part.substr(eq + 1);
    char* end = nullptr;
    double x = std::strtod(val.c_str(), &end);
    if (val.empty() || *end != '\0') throw bad("'" + val + "' is not a number");
    if (name == "v")
      v = x;
    else if (name == "theta")
      th = x;
    else
      throw bad("unknown name '" + name + "'");
  }
  if (std::isnan(v) || std::isnan(th))
    throw InputError({Diagnostic{"", 0, 0, "--at", "'" + s + "': give both v and theta"}});
  return {v, th};
}

CommandRegistrar reg("surface", 62, [](CLI::App& app, AppContext&) {
  auto* sub = app.add_subcommand("surface", "Work with stored response surfaces");
  sub->require_subcommand(1);
  auto* ev =
      sub->add_subcommand("eval", "Evaluate a stored surface task at impact points (as dispersion does)");
  auto a = std::make_shared<EvalArgs>();
  auto store = add_store_option(ev);
  ev->add_option("key", a->key, "key (or unique prefix) of a surface task")->required();
  ev->add_option("--at", a->at, "impact point v=M_PER_S,theta=DEG (repeatable)")->required();
  ev->add_option("--format", a->format, "table or json")
      ->check(CLI::IsMember({"table", "json"}))
      ->capture_default_str();
  return std::function<int()>([a, store]() {
    return run_store_command([&]() {
      std::vector<std::pair<double, double>> pts;
      for (const auto& s : a->at) pts.push_back(parse_at(s));
      store::Reader reader(resolve_store_path(*store));
      Json doc = reader.show(a->key);
      std::string key = doc.value("key", a->key);
      if (doc.value("stage", std::string()) != "surface")
        throw InputError({Diagnostic{"", 0, 0, "key",
                                     "task " + key + " is a '" + doc.value("stage", std::string("?")) +
                                         "' task, not a surface task"}});
      if (!doc.contains("result") || doc["result"].is_null())
        throw InputError({Diagnostic{"", 0, 0, "key", "surface task " + key + " has no result yet"}});
      surface::SurfaceSet set;
      try {
        set = surface::SurfaceSet::from_json(doc["result"]);
      } catch (const StageError& e) {
        throw InputError({Diagnostic{"", 0, 0, "key", "task " + key + ": " + e.what()}});
      }
      Json rows = Json::array();
      int outside = 0;
      for (auto [v, th] : pts) {
        Json r = {{"velocity_m_s", v}, {"angle_deg", th}};
        try {
          auto f = set.eval(v, th);
          r["fpf_loaded"] = f.fpf_loaded;
          r["rpf_loaded"] = f.rpf_loaded;
          r["dpf_loaded"] = f.dpf_loaded;
          r["aerosol_fraction"] = f.aerosol_fraction;
          r["outside_domain"] = f.outside_domain;
          r["below_threshold"] = f.below_threshold;
          outside += f.outside_domain;
        } catch (const StageError& e) {
          r["error"] = e.what();
        }
        rows.push_back(r);
      }
      if (a->format == "json") {
        std::cout << Json{{"key", key},
                          {"carrier_diameter", set.carrier_diameter()},
                          {"threshold_velocity", set.threshold_velocity()},
                          {"points", rows}}
                         .dump(2)
                  << "\n";
      } else {
        std::cout << "surface " << key << "  carrier " << set.carrier_diameter() * 1e6 << " um, domain v ["
                  << set.v_min() << ", " << set.v_max() << "] m/s, theta [" << set.theta_min() << ", "
                  << set.theta_max() << "] deg, threshold " << set.threshold_velocity() << " m/s\n";
        std::cout << std::setw(10) << "v_m_s" << std::setw(10) << "theta_deg" << std::setw(13) << "fpf_loaded"
                  << std::setw(13) << "rpf_loaded" << std::setw(13) << "dpf_loaded" << std::setw(13)
                  << "aerosol"
                  << "  note\n";
        for (const auto& r : rows) {
          std::cout << std::setw(10) << r["velocity_m_s"].get<double>() << std::setw(10)
                    << r["angle_deg"].get<double>();
          if (r.contains("error")) {
            std::cout << "  refused: " << r["error"].get<std::string>() << "\n";
            continue;
          }
          std::cout << std::setprecision(6);
          for (const char* c : {"fpf_loaded", "rpf_loaded", "dpf_loaded", "aerosol_fraction"})
            std::cout << std::setw(13) << r[c].get<double>();
          std::cout << "  "
                    << (r["below_threshold"].get<bool>()  ? "below threshold"
                        : r["outside_domain"].get<bool>() ? "outside domain (clamped)"
                                                          : "")
                    << "\n";
        }
        if (outside) std::cout << outside << " of " << rows.size() << " points outside the fitted domain\n";
      }
      bool refused = false;
      for (const auto& r : rows) refused |= r.contains("error");
      return int(refused ? kBadInput : kOk);
    });
  });
});

}  // namespace
}  // namespace dpiflow::cli
