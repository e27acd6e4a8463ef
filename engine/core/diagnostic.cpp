#include "engine/core/diagnostic.hpp"

namespace dpiflow {

std::string Diagnostic::format() const {
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line > 0) out += ":" + std::to_string(line);
    if (column > 0) out += ":" + std::to_string(column);
    out += ": ";
  }
  out += "error: ";
  if (!path.empty()) out += path + ": ";
  out += message;
  return out;
}

static std::string join(const std::vector<Diagnostic>& d) {
  std::string s;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (i) s += "\n";
    s += d[i].format();
  }
  return s;
}

InputError::InputError(std::vector<Diagnostic> diags)
    : std::runtime_error(join(diags)), diags_(std::move(diags)) {}

}  // namespace dpiflow
