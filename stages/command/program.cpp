#include "stages/command/program.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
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

namespace {

// What the child does between clone and exec. It shares the worker's memory (CLONE_VM) while the worker waits
// (CLONE_VFORK), so it only makes system calls: no allocation, no stdio, nothing written but its own stack.
struct ChildSetup {
  char** argv;
  const char* cwd;  // nullptr = stay
  int in_fd, out_fd;
  pid_t parent;
  sigset_t mask;  // the worker's signal mask, restored just before exec
};

void child_fail(const char* msg, std::size_t n, int code) {
  [[maybe_unused]] auto w = ::write(2, msg, n);
  ::_exit(code);
}

// A worker's handler must not run in the child (it would run on the worker's memory): handled signals go back
// to their default, ignored ones stay ignored across exec as before, except SIGPIPE (the worker ignores it).
void reset_handlers() {
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  for (int sig = 1; sig < NSIG; ++sig) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0) continue;
    if (sig == SIGPIPE || (old.sa_handler != SIG_IGN && old.sa_handler != SIG_DFL))
      ::sigaction(sig, &dfl, nullptr);
  }
}

int child_main(void* arg) {
  const auto* s = static_cast<const ChildSetup*>(arg);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != s->parent) ::_exit(1);
  ::dup2(s->in_fd, 0);
  ::dup2(s->out_fd, 1);
  reset_handlers();
  if (s->cwd && ::chdir(s->cwd) != 0) {
    const char msg[] = "dpiflow command stage: cannot enter the work directory\n";
    child_fail(msg, sizeof msg - 1, 126);
  }
  ::sigprocmask(SIG_SETMASK, &s->mask, nullptr);
  ::execv(s->argv[0], s->argv);
  const char msg[] = "dpiflow command stage: exec failed\n";
  child_fail(msg, sizeof msg - 1, 127);
  return 127;
}

// Start the child as posix_spawn does (clone with CLONE_VM | CLONE_VFORK): no copy of the worker's page
// tables, which fork paid for each task and the child then threw away at exec. Signals stay blocked
// in the worker until the child has exec'd.
pid_t start_child(ChildSetup& setup) {
  constexpr std::size_t stack_size = 64 * 1024;
  std::vector<char> stack(stack_size);
  sigset_t all;
  ::sigfillset(&all);
  ::pthread_sigmask(SIG_SETMASK, &all, &setup.mask);
  pid_t pid = ::clone(child_main, stack.data() + stack_size, CLONE_VM | CLONE_VFORK | SIGCHLD, &setup);
  const int saved = errno;
  ::pthread_sigmask(SIG_SETMASK, &setup.mask, nullptr);
  errno = saved;
  return pid;
}

}  // namespace

ProgramRun run_program(const std::vector<std::string>& argv_s, const std::string& cwd,
                       const std::string& stdin_text) {
  int in[2], out[2];
  if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  std::vector<std::string> args = argv_s;
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ChildSetup setup{argv.data(), cwd.empty() ? nullptr : cwd.c_str(), in[0], out[1], ::getpid(), {}};
  pid_t pid = start_child(setup);
  if (pid < 0) {
    const int e = errno;
    for (int fd : {in[0], in[1], out[0], out[1]}) ::close(fd);
    throw std::runtime_error(std::string("clone: ") + std::strerror(e));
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
