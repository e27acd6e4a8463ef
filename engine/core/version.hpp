#pragma once
namespace dpiflow {
// "0.1.0+<git describe>" of the build; recorded with every attempt.
const char* version();
}  // namespace dpiflow
