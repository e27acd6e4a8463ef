// A problem found in user input, located as precisely as we can: file, line, column and key path.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

namespace dpiflow {

struct Diagnostic {
  std::string file;     // "" when not from a file
  int line = 0;         // 1-based; 0 = unknown
  int column = 0;       // 1-based; 0 = unknown
  std::string path;     // key path, e.g. "tasks.impact.sweep.velocity[2]"
  std::string message;  // what is wrong, and where possible how to fix it
  // "FILE:LINE:COL: error: PATH: MESSAGE"
  std::string format() const;
};

// Thrown when user input is invalid; carries every problem found, not only the first.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<Diagnostic> diags);
  const std::vector<Diagnostic>& diagnostics() const { return diags_; }

 private:
  std::vector<Diagnostic> diags_;
};

}  // namespace dpiflow
