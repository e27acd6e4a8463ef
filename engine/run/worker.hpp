// Running one stage attempt: shared by the `dpiflow worker` process (local pool) and the inline executor.
#pragma once
#include <string>

#include "engine/core/registry.hpp"
#include "engine/run/documents.hpp"

namespace dpiflow::run {

// Run `spec.run(input)`, catching every exception; a non-finite number in the output fails the attempt.
// Measures CPU seconds (self + waited children) and peak RSS of this process during the call.
// `measure_rss` = false skips the /proc reads (the inline executor: microsecond tasks). Rows the stage
// streams (StageContext::rows) go to one row file per table in `rows_dir` (the output references them),
// or stay in memory if it is "".
ResultFile run_stage_attempt(const StageSpec& spec, const StageInput& input, std::int64_t attempt,
                             bool measure_rss = true, const std::string& rows_dir = "");

// The worker's loop (docs/running.md, "Worker protocol"): read lines "run <input.json>" from `in_fd`; for
// each, send the attempt's stdout/stderr to its .stderr file, run the stage, write the result file
// atomically, then answer "done <result.json>" on `out_fd`. Returns 0 when `in_fd` is closed.
int worker_main(int in_fd, int out_fd, const StageRegistry& registry);

}  // namespace dpiflow::run
