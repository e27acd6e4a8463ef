// `dpiflow stages [NAME]`: the stages this build knows, with their parameter schemas.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "engine/cli/commands.hpp"
#include "engine/core/units.hpp"

namespace dpiflow::cli {
namespace {

const char* type_name(ParamType t) {
  switch (t) {
    case ParamType::Number:
      return "number";
    case ParamType::Integer:
      return "integer";
    case ParamType::Bool:
      return "bool";
    case ParamType::String:
      return "string";
    case ParamType::NumberList:
      return "number list";
    case ParamType::StringList:
      return "string list";
    case ParamType::Object:
      return "object";
  }
  return "?";
}

// The unit a parameter is shown in: its display unit, else its SI unit ("" for a dimensionless one).
std::string shown_unit(const ParamSpec& p) {
  return p.display_unit.empty() ? p.unit : p.display_unit;
}

// One number of a parameter in its display unit, without the unit. Integers are printed exactly.
std::string shown_number(const ParamSpec& p, double si) {
  if (p.type == ParamType::Integer && si == std::floor(si) && std::abs(si) <= 9007199254740992.0) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", si);
    return buf;
  }
  return format_number(to_display(si, shown_unit(p)));
}

std::string with_unit(const ParamSpec& p, std::string text) {
  const std::string u = shown_unit(p);
  return u.empty() ? text : text + " " + u;
}

// The default in the display unit: "100 um", "3.45e+09 Pa", "[0, 0, -9.81] m/s^2"; other values as JSON.
std::string shown_default(const ParamSpec& p) {
  const Json& v = p.default_value;
  if (v.is_number() && !v.is_boolean() && (p.type == ParamType::Number || p.type == ParamType::Integer))
    return with_unit(p, shown_number(p, v.get<double>()));
  if (p.type == ParamType::NumberList && v.is_array() && !v.empty()) {
    std::string text = "[";
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_number()) return v.dump();
      text += (i ? ", " : "") + shown_number(p, v[i].get<double>());
    }
    return with_unit(p, text + "]");
  }
  return v.dump();
}

// The bounds in the display unit: "range 10 .. 2000 um", "range >= 0 s", "range <= 1".
std::string shown_range(const ParamSpec& p) {
  if (p.min && p.max)
    return "range " + shown_number(p, *p.min) + " .. " + with_unit(p, shown_number(p, *p.max));
  if (p.min) return "range >= " + with_unit(p, shown_number(p, *p.min));
  return "range <= " + with_unit(p, shown_number(p, *p.max));
}

CommandRegistrar reg("stages", 90, [](CLI::App& app, AppContext& ctx) {
  auto* sub = app.add_subcommand("stages", "List the stages and their parameter schemas");
  auto name = std::make_shared<std::string>();
  sub->add_option("name", *name, "show one stage's parameters");
  return std::function<int()>([&ctx, name]() {
    if (name->empty()) {
      for (const auto& n : ctx.registry.names()) {
        const auto* s = ctx.registry.find(n);
        std::cout << n << " (version " << s->version << ")  " << s->doc << "\n";
      }
      return int(kOk);
    }
    const auto* s = ctx.registry.find(*name);
    if (!s) {
      std::cerr << "dpiflow: error: unknown stage '" << *name << "'";
      auto hint = ctx.registry.suggest(*name);
      if (!hint.empty()) std::cerr << " (did you mean '" << hint << "'?)";
      std::cerr << "\n";
      return int(kBadInput);
    }
    std::cout << s->name << " (version " << s->version << ")\n  " << s->doc << "\n\nparameters:\n";
    for (const auto& p : s->params) {
      std::cout << "  " << p.path << " : " << type_name(p.type);
      if (!p.unit.empty()) std::cout << " [" << shown_unit(p) << "]";
      if (!p.default_value.is_null())
        std::cout << " = " << shown_default(p);
      else
        std::cout << " (required)";
      if (p.min || p.max) std::cout << ", " << shown_range(p);
      if (!p.choices.empty()) {
        std::cout << ", one of";
        for (const auto& c : p.choices) std::cout << " " << c;
      }
      std::cout << "\n      " << p.doc << "\n";
    }
    if (!s->views.empty()) {
      std::cout << "\nviews:";
      for (const auto& v : s->views) std::cout << " " << v.name;
      std::cout << "\n";
    }
    return int(kOk);
  });
});

}  // namespace
}  // namespace dpiflow::cli
