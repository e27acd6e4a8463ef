// The builders of the parameter schema a stage declares (ParamSpec, stage.hpp): make_param sets every field;
// the short forms in dpiflow::param (a number with unit and bounds, an integer, a choice of strings, ...) are
// what the stages write their schemas with (`using namespace dpiflow::param;`).
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/stage.hpp"

namespace dpiflow {

struct ParamBounds {
  std::optional<double> min, max;  // inclusive, SI
};

inline ParamSpec make_param(std::string path, ParamType type, Json default_value, std::string doc,
                            std::string unit = "", std::string display_unit = "", ParamBounds bounds = {},
                            std::vector<std::string> choices = {}) {
  ParamSpec p;
  p.path = std::move(path);
  p.type = type;
  p.unit = std::move(unit);
  p.display_unit = std::move(display_unit);
  p.default_value = std::move(default_value);
  p.min = bounds.min;
  p.max = bounds.max;
  p.choices = std::move(choices);
  p.doc = std::move(doc);
  return p;
}

namespace param {

// A number in SI `unit` ("" = dimensionless), shown in `display_unit` ("" = unit), inclusive SI bounds.
inline ParamSpec num(std::string path, std::string unit, std::string display_unit, Json def,
                     std::optional<double> min, std::optional<double> max, std::string doc) {
  return make_param(std::move(path), ParamType::Number, std::move(def), std::move(doc), std::move(unit),
                    std::move(display_unit), {min, max});
}

inline ParamSpec integer(std::string path, Json def, std::optional<double> min, std::optional<double> max,
                         std::string doc) {
  return make_param(std::move(path), ParamType::Integer, std::move(def), std::move(doc), "", "", {min, max});
}

// A string; `choices` empty = any text.
inline ParamSpec text(std::string path, std::string def, std::vector<std::string> choices, std::string doc) {
  return make_param(std::move(path), ParamType::String, std::move(def), std::move(doc), "", "", {},
                    std::move(choices));
}

inline ParamSpec boolean(std::string path, bool def, std::string doc) {
  return make_param(std::move(path), ParamType::Bool, def, std::move(doc));
}

// A list of strings, each one of `choices` (empty = any).
inline ParamSpec text_list(std::string path, Json def, std::vector<std::string> choices, std::string doc) {
  return make_param(std::move(path), ParamType::StringList, std::move(def), std::move(doc), "", "", {},
                    std::move(choices));
}

inline ParamSpec number_list(std::string path, std::string unit, std::string display_unit, Json def,
                             std::string doc) {
  return make_param(std::move(path), ParamType::NumberList, std::move(def), std::move(doc), std::move(unit),
                    std::move(display_unit));
}

// A free-form value (mapping or list) that the stage checks itself.
inline ParamSpec object(std::string path, Json def, std::string doc) {
  return make_param(std::move(path), ParamType::Object, std::move(def), std::move(doc));
}

}  // namespace param
}  // namespace dpiflow
