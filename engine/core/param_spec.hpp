// One builder for the parameter schema a stage declares (ParamSpec, stage.hpp). Stages wrap it in their own
// short forms (a number with unit and bounds, an integer, a choice of strings); the fields are set here only.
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

}  // namespace dpiflow
