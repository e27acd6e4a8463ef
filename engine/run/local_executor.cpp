#include "engine/run/local_executor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "engine/run/result_event.hpp"

namespace dpiflow::run {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

const char* signal_name(int sig) {
  switch (sig) {
    case SIGABRT:
      return "SIGABRT";
    case SIGSEGV:
      return "SIGSEGV";
    case SIGKILL:
      return "SIGKILL";
    case SIGTERM:
      return "SIGTERM";
    case SIGINT:
      return "SIGINT";
    case SIGBUS:
      return "SIGBUS";
    case SIGFPE:
      return "SIGFPE";
    case SIGILL:
      return "SIGILL";
    case SIGPIPE:
      return "SIGPIPE";
    default:
      return "signal";
  }
}

}  // namespace

std::string describe_wait_status(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    int sig = WTERMSIG(status);
    std::string s = "killed by signal " + std::to_string(sig) + " (" + signal_name(sig) + ")";
    if (sig == SIGKILL) s += ", possibly out of memory";
    return s;
  }
  return "wait status " + std::to_string(status);
}

LocalExecutor::LocalExecutor(LocalExecutorOptions opt) : opt_(std::move(opt)) {
  if (opt_.slots == 0) opt_.slots = 1;
  // A write to a dead worker's pipe must give EPIPE, not kill the coordinator.
  ::signal(SIGPIPE, SIG_IGN);
  workers_.reserve(opt_.slots);
}

LocalExecutor::~LocalExecutor() {
  for (auto& w : workers_) {
    int st = 0;
    kill_and_reap(w, &st);
  }
}

std::size_t LocalExecutor::free_slots() const {
  return opt_.slots - running();
}

std::size_t LocalExecutor::running() const {
  return std::size_t(std::count_if(workers_.begin(), workers_.end(), [](const Worker& w) { return w.busy; }));
}

std::vector<pid_t> LocalExecutor::worker_pids() const {
  std::vector<pid_t> out;
  for (const auto& w : workers_)
    if (w.pid > 0) out.push_back(w.pid);
  return out;
}

bool LocalExecutor::spawn(Worker& w, std::string* error) {
  int cmd[2], rep[2];
  if (::pipe2(cmd, O_CLOEXEC) != 0) {
    *error = std::string("pipe: ") + std::strerror(errno);
    return false;
  }
  if (::pipe2(rep, O_CLOEXEC) != 0) {
    *error = std::string("pipe: ") + std::strerror(errno);
    ::close(cmd[0]);
    ::close(cmd[1]);
    return false;
  }
  // Everything the child needs is prepared before fork (no allocation after it).
  std::vector<std::string> args{opt_.argv0.empty() ? opt_.exe : opt_.argv0};
  for (const auto& a : opt_.extra_args) args.push_back(a);
  for (const char* a : {"worker", "--in-fd"}) args.emplace_back(a);
  args.push_back(std::to_string(cmd[0]));
  args.emplace_back("--out-fd");
  args.push_back(std::to_string(rep[1]));
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();

  pid_t pid = ::fork();
  if (pid < 0) {
    *error = std::string("fork: ") + std::strerror(errno);
    for (int fd : {cmd[0], cmd[1], rep[0], rep[1]}) ::close(fd);
    return false;
  }
  if (pid == 0) {
    ::setpgid(0, 0);                     // own group: a timeout kills the task's whole process tree
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // the coordinator died (even by SIGKILL): so do we
    if (::getppid() != parent) ::_exit(1);
    ::fcntl(cmd[0], F_SETFD, 0);
    ::fcntl(rep[1], F_SETFD, 0);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    for (int s : {SIGPIPE, SIGINT, SIGTERM, SIGCHLD}) ::signal(s, SIG_DFL);
    int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    ::execv(opt_.exe.c_str(), argv.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also from the parent, so the group exists before we may need to kill it
  ::close(cmd[0]);
  ::close(rep[1]);
  w = Worker{};
  w.pid = pid;
  w.to = cmd[1];
  w.from = rep[0];
  ++started_;
  return true;
}

void LocalExecutor::close_fds(Worker& w) {
  if (w.to >= 0) ::close(w.to);
  if (w.from >= 0) ::close(w.from);
  w.to = w.from = -1;
}

void LocalExecutor::kill_and_reap(Worker& w, int* status) {
  close_fds(w);
  if (w.pid > 0) {
    ::kill(-w.pid, SIGKILL);  // the group: the worker and any program it started
    ::kill(w.pid, SIGKILL);
    while (::waitpid(w.pid, status, 0) < 0 && errno == EINTR) {
    }
  }
  w.pid = -1;
  w.busy = false;
}

bool LocalExecutor::send(Worker& w, const std::string& line) {
  const char* p = line.data();
  std::size_t n = line.size();
  while (n > 0) {
    ssize_t k = ::write(w.to, p, n);
    if (k < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += k;
    n -= std::size_t(k);
  }
  return true;
}

void LocalExecutor::submit(std::vector<Job> batch) {
  for (auto& job : batch) {
    if (free_slots() == 0) throw std::logic_error("LocalExecutor::submit: no free slot");
    SpoolPaths paths = spool_paths(opt_.spool, job.key, job.attempt);
    Json doc = input_to_json(std::move(job.input), job.name, job.labels);  // the rows moved, not copied
    doc["attempt"] = job.attempt;
    doc["result_path"] = paths.result;
    doc["stderr_path"] = paths.stderr_file;
    {
      std::ofstream out(paths.input, std::ios::binary | std::ios::trunc);
      out << doc.dump();
      if (!out) throw std::runtime_error("cannot write " + paths.input);
    }
    // An idle live worker, else a new one (lazily: never more than `slots`).
    Worker* w = nullptr;
    for (auto& x : workers_)
      if (x.pid > 0 && !x.busy) {
        w = &x;
        break;
      }
    for (int tries = 0; tries < 2; ++tries) {
      if (!w) {
        auto it = std::find_if(workers_.begin(), workers_.end(), [](const Worker& x) { return x.pid <= 0; });
        if (it == workers_.end()) {
          workers_.emplace_back();
          it = workers_.end() - 1;
        }
        std::string err;
        if (!spawn(*it, &err)) throw std::runtime_error("cannot start a worker: " + err);
        w = &*it;
      }
      if (send(*w, "run " + paths.input + "\n")) break;
      int st = 0;  // it died while idle: replace it
      kill_and_reap(*w, &st);
      w = nullptr;
    }
    if (!w) throw std::runtime_error("cannot start a worker that accepts work");
    w->busy = true;
    w->key = job.key;
    w->attempt = job.attempt;
    w->timeout_s = job.timeout_s;
    w->paths = paths;
    w->start = std::chrono::steady_clock::now();
    w->buf.clear();
  }
}

Event LocalExecutor::ended(Worker& w, EventKind kind, const std::string& why) {
  Event e;
  e.key = w.key;
  e.attempt = w.attempt;
  e.kind = kind;
  e.wall_s = seconds_since(w.start);
  e.job_id = std::to_string(w.pid);
  int status = 0;
  kill_and_reap(w, &status);
  std::string msg = why;
  if (kind == EventKind::Crashed) msg += " (" + describe_wait_status(status) + ")";
  const std::string tail = file_tail(w.paths.stderr_file);
  if (!tail.empty()) msg += "\n--- stderr tail ---\n" + tail;
  e.error = msg;
  e.result_path = w.paths.result;
  return e;
}

Event LocalExecutor::finished(Worker& w) {
  Event e = result_event(w.key, w.attempt, w.paths, std::to_string(w.pid));
  e.wall_s = seconds_since(w.start);  // the attempt as the coordinator saw it, hand-over included
  w.busy = false;
  return e;
}

std::vector<Event> LocalExecutor::poll(double wait_s) {
  std::vector<Event> events;
  std::vector<pollfd> fds;
  std::vector<std::size_t> idx;
  double wait = std::max(0.0, wait_s);
  for (std::size_t i = 0; i < workers_.size(); ++i) {
    auto& w = workers_[i];
    if (!w.busy) continue;
    fds.push_back(pollfd{w.from, POLLIN, 0});
    idx.push_back(i);
    if (w.timeout_s > 0) wait = std::min(wait, std::max(0.0, w.timeout_s - seconds_since(w.start)));
  }
  if (fds.empty()) return events;
  int n = ::poll(fds.data(), fds.size(), int(wait * 1000.0 + 0.999));
  if (n > 0) {
    for (std::size_t j = 0; j < fds.size(); ++j) {
      if (!(fds[j].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      auto& w = workers_[idx[j]];
      char chunk[4096];
      ssize_t k = ::read(w.from, chunk, sizeof chunk);
      if (k > 0) {
        w.buf.append(chunk, std::size_t(k));
        auto nl = w.buf.find('\n');
        if (nl != std::string::npos) {
          const std::string line = w.buf.substr(0, nl);
          w.buf.erase(0, nl + 1);
          if (line == "done " + w.paths.result) {
            events.push_back(finished(w));
          } else {
            events.push_back(ended(w, EventKind::Crashed, "worker sent an unexpected reply '" + line + "'"));
          }
        }
      } else if (k == 0 || (errno != EINTR && errno != EAGAIN)) {
        events.push_back(ended(w, EventKind::Crashed, "worker process died while running the task"));
      }
    }
  }
  for (auto& w : workers_) {
    if (w.busy && w.timeout_s > 0 && seconds_since(w.start) >= w.timeout_s) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "timed out after %g s", w.timeout_s);
      events.push_back(ended(w, EventKind::Timeout, buf));
    }
  }
  return events;
}

std::vector<Event> LocalExecutor::cancel_all() {
  std::vector<Event> events;
  for (auto& w : workers_) {
    if (w.busy) {
      events.push_back(ended(w, EventKind::Cancelled, "cancelled: the run was interrupted"));
    } else if (w.pid > 0) {
      int st = 0;
      kill_and_reap(w, &st);
    }
  }
  return events;
}

}  // namespace dpiflow::run
