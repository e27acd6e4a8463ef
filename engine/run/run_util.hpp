// Small helpers shared by the scheduler's source files (private to engine/run).
#pragma once
#include <chrono>
#include <filesystem>
#include <string>

namespace dpiflow::run {

inline double now_unix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

inline bool dir_has_files(const std::string& dir) {
  std::error_code ec;
  if (dir.empty() || !std::filesystem::is_directory(dir, ec)) return false;
  return !std::filesystem::is_empty(dir, ec);
}

inline std::string first_line(const std::string& s) {
  auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

}  // namespace dpiflow::run
