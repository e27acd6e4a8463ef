// Finding and running the `command` stage's program.
#pragma once
#include <string>
#include <vector>

namespace dpiflow::command_stage {

// `name` as given if it contains a '/', else the first executable match on $PATH. "" with *error if none.
std::string resolve_program(const std::string& name, std::string* error);

struct ProgramRun {
  int wait_status = 0;  // as from waitpid
  std::string out;      // what it printed on stdout
};

// Run argv[0] (a resolved path) with `stdin_text` on its stdin, its stdout captured, its stderr inherited
// (the attempt's stderr file), in `cwd` ("" = current directory). The child dies with its parent
// (PR_SET_PDEATHSIG) and stays in the parent's process group, so a timeout that kills the worker's group
// kills it too.
ProgramRun run_program(const std::vector<std::string>& argv, const std::string& cwd,
                       const std::string& stdin_text);

std::string describe_status(int wait_status);

}  // namespace dpiflow::command_stage
