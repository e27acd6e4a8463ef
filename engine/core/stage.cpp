#include "engine/core/stage.hpp"

#include <cmath>

namespace dpiflow {

bool all_finite(const Json& doc) {
  switch (doc.type()) {
    case Json::value_t::number_float:
      return std::isfinite(doc.get<double>());
    case Json::value_t::array:
    case Json::value_t::object:
      for (const auto& v : doc)
        if (!all_finite(v)) return false;
      return true;
    default:
      return true;
  }
}

}  // namespace dpiflow
