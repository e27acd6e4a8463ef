#include "stages/command/program.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace dpiflow::command_stage {

std::string resolve_program(const std::string& name, std::string* error) {
  auto usable = [](const std::string& p) {
    struct stat sb {};
    return ::stat(p.c_str(), &sb) == 0 && S_ISREG(sb.st_mode) && ::access(p.c_str(), R_OK | X_OK) == 0;
  };
  if (name.empty()) {
    *error = "the command is empty";
    return "";
  }
  if (name.find('/') != std::string::npos) {
    if (usable(name)) return name;
    *error = "program '" + name + "' is not a readable executable file";
    return "";
  }
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    auto end = dirs.find(':', start);
    if (end == std::string::npos) end = dirs.size();
    std::string dir = dirs.substr(start, end - start);
    if (dir.empty()) dir = ".";
    std::string cand = dir + "/" + name;
    if (usable(cand)) return cand;
    start = end + 1;
  }
  *error = "program '" + name + "' not found on PATH";
  return "";
}

std::string describe_status(int st) {
  if (WIFEXITED(st)) return "exit status " + std::to_string(WEXITSTATUS(st));
  if (WIFSIGNALED(st)) return "killed by signal " + std::to_string(WTERMSIG(st));
  return "wait status " + std::to_string(st);
}

ProgramRun run_program(const std::vector<std::string>& argv_s, const std::string& cwd,
                       const std::string& stdin_text) {
  int in[2], out[2];
  if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  std::vector<std::string> args = argv_s;
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(1);
    ::dup2(in[0], 0);
    ::dup2(out[1], 1);
    ::signal(SIGPIPE, SIG_DFL);
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) {
      const char msg[] = "dpiflow command stage: cannot enter the work directory\n";
      [[maybe_unused]] auto n = ::write(2, msg, sizeof msg - 1);
      ::_exit(126);
    }
    ::execv(argv[0], argv.data());
    const char msg[] = "dpiflow command stage: exec failed\n";
    [[maybe_unused]] auto n = ::write(2, msg, sizeof msg - 1);
    ::_exit(127);
  }
  ::close(in[0]);
  ::close(out[1]);
  // Feed stdin and drain stdout together: a program that prints before reading everything must not deadlock
  // us.
  ::signal(SIGPIPE, SIG_IGN);
  ::fcntl(in[1], F_SETFL, O_NONBLOCK);
  ProgramRun r;
  std::size_t written = 0;
  int wfd = in[1];
  if (stdin_text.empty()) {
    ::close(wfd);
    wfd = -1;
  }
  bool reading = true;
  char buf[65536];
  while (reading || wfd >= 0) {
    pollfd fds[2];
    nfds_t nf = 0;
    if (reading) fds[nf++] = pollfd{out[0], POLLIN, 0};
    if (wfd >= 0) fds[nf++] = pollfd{wfd, POLLOUT, 0};
    if (::poll(fds, nf, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (nfds_t k = 0; k < nf; ++k) {
      if (!fds[k].revents) continue;
      if (fds[k].fd == out[0]) {
        ssize_t n = ::read(out[0], buf, sizeof buf);
        if (n > 0)
          r.out.append(buf, std::size_t(n));
        else if (n == 0 || (errno != EINTR && errno != EAGAIN))
          reading = false;
      } else {
        ssize_t n = ::write(wfd, stdin_text.data() + written, stdin_text.size() - written);
        if (n > 0) written += std::size_t(n);
        if ((n < 0 && errno != EAGAIN && errno != EINTR) || written == stdin_text.size()) {
          ::close(wfd);  // done, or the program stopped reading (EPIPE): fine, it may not need all of it
          wfd = -1;
        }
      }
    }
  }
  if (wfd >= 0) ::close(wfd);
  ::close(out[0]);
  while (::waitpid(pid, &r.wait_status, 0) < 0 && errno == EINTR) {
  }
  return r;
}

}  // namespace dpiflow::command_stage
