// Values at a dotted path ("carrier.diameter") in a JSON document of nested objects, the one lookup the
// stages share for parameters, labels and results. A level may also hold the rest of the path as one flat key
// ({"carrier.diameter": ..} or {"carrier": {"diameter": ..}}); the flat key wins where both exist.
#pragma once
#include <optional>
#include <string_view>

#include "engine/core/json.hpp"

namespace dpiflow {

// The value at `dotted`, or nullptr if a segment is missing or a level is not an object.
const Json* json_at(const Json& doc, std::string_view dotted);

// The number at `dotted`, or nullopt if there is none or the value is not a number (booleans are not).
std::optional<double> number_at(const Json& doc, std::string_view dotted);

// The number at `dotted`, or `fallback`.
double number_at(const Json& doc, std::string_view dotted, double fallback);

}  // namespace dpiflow
