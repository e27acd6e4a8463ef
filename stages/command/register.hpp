#pragma once
#include "engine/core/registry.hpp"

namespace dpiflow {
// The `command` stage: params {command: [program, arg, ...], ...anything else}. The program gets the task's
// input document (stage, key, params, upstream results) as JSON on stdin and prints one JSON object on stdout
// (or writes result.json in its working directory). The sha256 of the program file is part of the stage
// version.
void register_command_stages(StageRegistry& registry);
}  // namespace dpiflow
