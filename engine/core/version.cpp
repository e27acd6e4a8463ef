#include "engine/core/version.hpp"
namespace dpiflow {
const char* version() {
  return DPIFLOW_VERSION_STRING;
}
}  // namespace dpiflow
