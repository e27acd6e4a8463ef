// `dpiflow stages [NAME]`: the stages this build knows, with their parameter schemas.
#include <iostream>

#include "engine/cli/commands.hpp"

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
      if (!p.unit.empty()) std::cout << " [" << (p.display_unit.empty() ? p.unit : p.display_unit) << "]";
      if (!p.default_value.is_null())
        std::cout << " = " << p.default_value.dump();
      else
        std::cout << " (required)";
      if (p.min || p.max)
        std::cout << "  range " << (p.min ? std::to_string(*p.min) : "-inf") << " .. "
                  << (p.max ? std::to_string(*p.max) : "inf") << " (SI)";
      if (!p.choices.empty()) {
        std::cout << "  one of";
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
