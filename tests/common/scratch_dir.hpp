// A temporary directory for one test, removed with everything in it when the test ends.
#pragma once
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace dpiflow::testing {

struct ScratchDir {
  std::string path;
  ScratchDir() {
    char tmpl[] = "/tmp/dpiflow-test-XXXXXX";
    path = ::mkdtemp(tmpl);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  // Writes `text` to <path>/<name> (executable by its owner if `exec`) and returns its path.
  std::string file(const std::string& name, const std::string& text, bool exec = false) const {
    const std::string p = path + "/" + name;
    std::ofstream(p) << text;
    if (exec) std::filesystem::permissions(p, std::filesystem::perms::owner_all);
    return p;
  }
};

}  // namespace dpiflow::testing
