// Running a short-lived helper program (sbatch, squeue, ...) and collecting what it printed, with a timeout.
#pragma once
#include <string>
#include <vector>

namespace dpiflow::run {

struct ProgramResult {
  int status = -1;  // exit status; -1 = could not start, timed out or killed by a signal
  bool timed_out = false;
  std::string out;  // stdout and stderr, interleaved
  bool ok() const { return status == 0; }
};

// Runs argv[0] (looked up on PATH) with stdin from /dev/null; kills it after `timeout_s`.
ProgramResult run_program(const std::vector<std::string>& argv, double timeout_s);

// Is `name` an executable on PATH?
bool on_path(const std::string& name);

}  // namespace dpiflow::run
