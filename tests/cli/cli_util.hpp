// Driving the built `dpiflow` binary (DPIFLOW_BIN) from tests: run a command, capture exit code and output;
// start one in the background; temporary campaign directories.
#pragma once
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../common/scratch_dir.hpp"

namespace dpiflow::testing {

struct CliResult {
  int code = -1;
  std::string out, err;
};

inline std::string slurp_file(const std::string& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Starts `exe` (DPIFLOW_BIN by default) with `args` in `cwd`, stdin from /dev/null, stdout/stderr into the
// files `out`/`err` (no shell involved); returns the child's pid.
inline pid_t spawn_dpiflow(const std::vector<std::string>& args, const std::string& cwd,
                           const std::string& out, const std::string& err,
                           const std::string& exe = DPIFLOW_BIN) {
  std::vector<std::string> a{exe};
  a.insert(a.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = ::fork();
  if (pid == 0) {
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(126);
    int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int in = ::open("/dev/null", O_RDONLY);
    ::dup2(in, 0);
    ::dup2(o, 1);
    ::dup2(e, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

// Runs DPIFLOW_BIN with `args` in `cwd`; stdout/stderr captured through files.
inline CliResult dpiflow(const std::vector<std::string>& args, const std::string& cwd = "") {
  char tmpl[] = "/tmp/dpiflow-cli-out-XXXXXX";
  std::string dir = ::mkdtemp(tmpl);
  const std::string out = dir + "/out", err = dir + "/err";
  const pid_t pid = spawn_dpiflow(args, cwd, out, err);
  int st = 0;
  ::waitpid(pid, &st, 0);
  CliResult r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  r.out = slurp_file(out);
  r.err = slurp_file(err);
  std::filesystem::remove_all(dir);
  return r;
}

// One scratch directory per test process, removed when the process exits (ctest runs every test in its own
// process, so every test gets its own).
inline std::filesystem::path scratch_dir() {
  static const ScratchDir d;
  return d.path;
}

// The same with `args` split on spaces (for arguments without spaces), run in `cwd` (created if missing).
inline CliResult dpiflow_line(const std::string& args, const std::filesystem::path& cwd = scratch_dir()) {
  std::vector<std::string> words;
  std::istringstream in(args);
  for (std::string w; in >> w;) words.push_back(w);
  std::filesystem::create_directories(cwd);
  return dpiflow(words, cwd.string());
}

// Polls the store until `n` attempts have `status` (a line of `SELECT count(*)` output starting with n), for
// at most `max_s` seconds; false on time-out.
inline bool wait_for_attempts(const std::string& store, const std::string& status, int n, double max_s = 30) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string want = "\n" + std::to_string(n);
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < max_s) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    auto r = dpiflow({"sql", "--store", store, "SELECT count(*) FROM attempt WHERE status = '" + status + "'",
                      "--format", "csv"});
    if (r.code == 0 && r.out.find(want) != std::string::npos) return true;
  }
  return false;
}

// A `dpiflow` process in the background (its own output files), for signals and kills.
struct Background {
  pid_t pid = -1;
  std::string out, err;
  Background(const std::vector<std::string>& args, const std::string& cwd, const std::string& logdir,
             const std::string& exe = DPIFLOW_BIN) {
    out = logdir + "/bg.out";
    err = logdir + "/bg.err";
    pid = spawn_dpiflow(args, cwd, out, err, exe);
  }
  // Exit code (128+signal if killed); -1 if still running after `max_s`.
  int wait(double max_s = 60) {
    auto t0 = std::chrono::steady_clock::now();
    for (;;) {
      int st = 0;
      pid_t r = ::waitpid(pid, &st, WNOHANG);
      if (r == pid) {
        pid = -1;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > max_s) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  bool running() {
    if (pid <= 0) return false;
    int st = 0;
    pid_t r = ::waitpid(pid, &st, WNOHANG);
    if (r == pid) {
      pid = -1;
      exit_status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      return false;
    }
    return true;
  }
  ~Background() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  int exit_status = -1;
};

}  // namespace dpiflow::testing
