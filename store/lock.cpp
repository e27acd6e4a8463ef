#include "store/lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <vector>

#include "store/store.hpp"

namespace dpiflow::store {
namespace {

std::string now_utc() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

std::string hostname() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

// The process's arguments from /proc/self/cmdline.
std::vector<std::string> own_argv() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  std::string cur;
  for (char c : all) {
    if (c == '\0') {
      args.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  return args;
}

std::string read_fd(int fd) {
  std::string out;
  char buf[512];
  off_t off = 0;
  for (;;) {
    ssize_t n = pread(fd, buf, sizeof buf, off);
    if (n <= 0) break;
    out.append(buf, std::size_t(n));
    off += n;
  }
  return out;
}

// Parse the "key=value" lines written by the holder into the human sentence used in messages.
std::string describe(const std::string& text) {
  std::istringstream in(text);
  std::string line, pid = "?", host = "?", since = "?", cmd = "dpiflow";
  while (std::getline(in, line)) {
    auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    auto k = line.substr(0, eq), v = line.substr(eq + 1);
    if (k == "pid")
      pid = v;
    else if (k == "host")
      host = v;
    else if (k == "since")
      since = v;
    else if (k == "command")
      cmd = v;
  }
  return cmd + " (pid " + pid + " on host " + host + ", since " + since + ")";
}

}  // namespace

std::string command_name(const std::vector<std::string>& argv) {
  if (argv.empty()) return "?";
  const auto base = argv[0].substr(argv[0].find_last_of('/') + 1);
  for (std::size_t i = 1; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "--log-level") {
      ++i;  // its value
      continue;
    }
    if (!a.empty() && a[0] == '-') continue;  // -q, --quiet, --log-level=X
    return base + " " + a;
  }
  return base;
}

CoordinatorLock::CoordinatorLock(const std::string& lock_path, const std::string& store_path) {
  // O_CLOEXEC: worker processes started with exec() must not inherit (and so keep) the lock.
  fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw StoreUnusable("cannot open lock file " + lock_path + ": " + std::strerror(errno));
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    int err = errno;
    std::string who = read_fd(fd_);
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) throw StoreBusy("store " + store_path + " is in use by " + describe(who));
    throw StoreUnusable("cannot lock " + lock_path + ": " + std::strerror(err));
  }
  std::string text = "pid=" + std::to_string(getpid()) + "\nhost=" + hostname() + "\nsince=" + now_utc() +
                     "\ncommand=" + command_name(own_argv()) + "\n";
  if (ftruncate(fd_, 0) != 0 || pwrite(fd_, text.data(), text.size(), 0) != ssize_t(text.size())) {
    // The lock is held; only the description is missing. Not fatal.
  }
}

CoordinatorLock::~CoordinatorLock() {
  if (fd_ >= 0) {
    // Leave the file (see header); clear the description so a reader does not name a finished process.
    if (ftruncate(fd_, 0) != 0) {
    }
    flock(fd_, LOCK_UN);
    ::close(fd_);
  }
}

std::string CoordinatorLock::holder(const std::string& lock_path) {
  // No lock probing here (a probe could make a starting coordinator fail): the holder writes its description
  // and clears it at exit; after a crash the text stays, so check that the pid still lives when it is ours.
  int fd = ::open(lock_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return "";
  std::string text = read_fd(fd);
  ::close(fd);
  if (text.empty()) return "";
  std::istringstream in(text);
  std::string line;
  long pid = 0;
  std::string host;
  while (std::getline(in, line)) {
    if (line.rfind("pid=", 0) == 0) pid = std::atol(line.c_str() + 4);
    if (line.rfind("host=", 0) == 0) host = line.substr(5);
  }
  if (host == hostname() && pid > 0 && kill(pid_t(pid), 0) != 0 && errno == ESRCH) return "";
  return describe(text);
}

}  // namespace dpiflow::store
