// The one document type that travels between the engine, the store and the stages.
#pragma once
#include <nlohmann/json.hpp>

namespace dpiflow {
// std::map-backed: keys are always sorted, so dump() is canonical for hashing.
using Json = nlohmann::json;
}  // namespace dpiflow
