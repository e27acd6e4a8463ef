// The coordinator lock: an exclusive flock(2) on "<store>.lock", held for the coordinator's lifetime. The
// file holds the holder's pid, host, start time and command as text, so a refused coordinator can name it. A
// process that dies releases the lock with its last file descriptor (the kernel does it), so a stale lock
// cannot exist; the file itself is never deleted (deleting it would let two processes lock two different
// inodes).
#pragma once
#include <string>
#include <vector>

namespace dpiflow::store {

// "dpiflow run" for the arguments of `dpiflow -q --log-level debug run wf.yaml`: the program's base name and
// its first argument that is not a global option (-q/--quiet, --log-level X, --log-level=X). The lock file
// records it as the holder's command.
std::string command_name(const std::vector<std::string>& argv);

class CoordinatorLock {
 public:
  // Takes the lock at once or throws StoreBusy naming the holder (StoreUnusable if the file cannot be opened
  // or locked).
  // `store_path` is only used in the message.
  CoordinatorLock(const std::string& lock_path, const std::string& store_path);
  ~CoordinatorLock();
  CoordinatorLock(const CoordinatorLock&) = delete;
  CoordinatorLock& operator=(const CoordinatorLock&) = delete;

  // "pid 1234 on host vm, since 2026-12-12 08:01:02 UTC" of the current holder of `lock_path` ("" if free or
  // unreadable). For `status` to say that a run is in progress.
  static std::string holder(const std::string& lock_path);

 private:
  int fd_ = -1;
};

}  // namespace dpiflow::store
