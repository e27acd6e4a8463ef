// The bad-input corpus (tests/bad_input/, see its README.md): every case is one input file and a `.expect`
// file beside it. Each case runs the real binary on a copy of its input in an empty directory and must exit
// with the expected code, print every expected message fragment on stderr and leave nothing behind (no
// store, no output directory). Children run under CPU-time and (outside sanitizer builds) address-space
// limits, so a case that blows up (an alias bomb with its limit gone) fails quickly instead of eating the
// machine.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/time.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "tests/cli/cli_util.hpp"

namespace fs = std::filesystem;
using dpiflow::testing::ScratchDir;
using dpiflow::testing::slurp_file;

namespace {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

struct Case {
  std::string name;
  fs::path input;
  std::string args;
  int exit = -1;
  std::vector<std::string> messages;
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

// Words split on blanks; "double quotes" group words (no escapes).
std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false, any = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
      any = true;
    } else if ((c == ' ' || c == '\t') && !quoted) {
      if (any) out.push_back(cur);
      cur.clear();
      any = false;
    } else {
      cur += c;
      any = true;
    }
  }
  if (any) out.push_back(cur);
  return out;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (auto p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

Case read_case(const fs::path& expect) {
  Case c;
  c.name = expect.stem().string();
  for (const auto& e : fs::directory_iterator(expect.parent_path()))
    if (e.path().stem() == expect.stem() && e.path().extension() != ".expect") c.input = e.path();
  std::istringstream in(slurp_file(expect.string()));
  for (std::string line; std::getline(in, line);) {
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) {
      ADD_FAILURE() << expect << ": not a `key: value` line: " << line;
      continue;
    }
    const std::string key = line.substr(0, colon), value = trim(line.substr(colon + 1));
    if (key == "args")
      c.args = value;
    else if (key == "exit")
      c.exit = std::stoi(value);
    else if (key == "message")
      c.messages.push_back(value);
    else
      ADD_FAILURE() << expect << ": unknown key '" << key << "'";
  }
  return c;
}

std::vector<Case> corpus() {
  std::vector<Case> out;
  for (const auto& e : fs::directory_iterator(fs::path(DPIFLOW_SOURCE_DIR) / "tests" / "bad_input"))
    if (e.path().extension() == ".expect") out.push_back(read_case(e.path()));
  std::sort(out.begin(), out.end(), [](const Case& a, const Case& b) { return a.name < b.name; });
  return out;
}

// Children inherit these: a runaway case is stopped (SIGXCPU, or bad_alloc past the address space). The
// previous limits come back when it goes out of scope (other tests of this executable run long children).
class ChildLimits {
 public:
  ChildLimits() {
    ::getrlimit(RLIMIT_CPU, &cpu_);
    ::getrlimit(RLIMIT_AS, &as_);
    rusage self{};
    ::getrusage(RUSAGE_SELF, &self);  // this process is under the limit too: leave it its own time
    const rlim_t soft = rlim_t(self.ru_utime.tv_sec + self.ru_stime.tv_sec) + 30;
    const rlimit cpu{std::min(soft, cpu_.rlim_max), cpu_.rlim_max};  // soft limits only
    ::setrlimit(RLIMIT_CPU, &cpu);
    if (!kSanitized) {
      const rlimit as{std::min<rlim_t>(rlim_t(2) << 30, as_.rlim_max), as_.rlim_max};
      ::setrlimit(RLIMIT_AS, &as);
    }
  }
  ~ChildLimits() {
    ::setrlimit(RLIMIT_CPU, &cpu_);
    ::setrlimit(RLIMIT_AS, &as_);
  }

 private:
  rlimit cpu_{}, as_{};
};

std::vector<std::string> left_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

void run_case(const Case& c) {
  SCOPED_TRACE("tests/bad_input/" + c.name + ".expect");
  ASSERT_FALSE(c.input.empty()) << "no input file " << c.name << ".* beside the .expect file";
  ASSERT_FALSE(c.args.empty()) << "no `args:` line";
  ASSERT_NE(c.exit, -1) << "no `exit:` line";
  ASSERT_FALSE(c.messages.empty()) << "no `message:` line";
  ScratchDir dir;
  const fs::path copy = fs::path(dir.path) / c.input.filename();
  fs::copy_file(c.input, copy);
  std::vector<std::string> args;
  for (const auto& w : words(c.args))
    args.push_back(replace_all(replace_all(w, "{file}", copy.string()), "{dir}", dir.path));
  const auto r = dpiflow::testing::dpiflow(args, dir.path);
  EXPECT_EQ(r.code, c.exit) << r.err;
  for (const auto& m : c.messages) {
    const std::string want = replace_all(m, "{file}", copy.string());
    EXPECT_NE(r.err.find(want), std::string::npos) << "missing on stderr: " << want << "\nstderr:\n" << r.err;
  }
  EXPECT_EQ(left_in(dir.path), std::vector<std::string>{c.input.filename().string()})
      << "the case left files beside its input (a store, an output directory)";
}

}  // namespace

TEST(BadInputCorpus, EveryCaseFailsCleanlyWithItsMessage) {
  const auto cases = corpus();
  ASSERT_GE(cases.size(), 30u) << "the corpus is smaller than expected: is tests/bad_input/ there?";
  const ChildLimits limits;
  for (const auto& c : cases) run_case(c);
}
