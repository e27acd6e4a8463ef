// The event of a job whose worker wrote its result file: shared by the executors that run workers (the local
// pool and Slurm), which differ only in how they learn that the file is there.
#pragma once
#include <cstdint>
#include <string>

#include "engine/run/documents.hpp"
#include "engine/run/executor.hpp"

namespace dpiflow::run {

// Reads and validates the attempt's result file: Finished with the output, or Failed with the stage's error
// (and the tail of the attempt's stderr) or with why the file is unusable. wall_s is the stage's own.
Event result_event(const std::string& key, std::int64_t attempt, const SpoolPaths& paths, std::string job_id);

}  // namespace dpiflow::run
