// SHA-256 (FIPS 180-4), for the `command` stage's program hash. The stage links engine/core only, so it
// carries its own small implementation (tested against the NIST vectors in tests/run/command_stage_test.cpp).
#pragma once
#include <string>

namespace dpiflow::command_stage {
std::string sha256_hex(const std::string& bytes);
}
