// SHA-256 (FIPS 180-4), our own implementation so that task keys never depend on a library's version.
// Tested against the NIST example vectors (tests/engine/sha256_test.cpp).
#pragma once
#include <string>

namespace dpiflow {
// Lower-case hex digest of `bytes`.
std::string sha256_hex(const std::string& bytes);
}  // namespace dpiflow
