// The coordinator lock: a second coordinator is refused at once and told who holds the store; the lock goes
// with the process that held it; read-only opens never need it.
#include <signal.h>
#include <sys/wait.h>

#include <chrono>

#include "store/lock.hpp"
#include "store/query.hpp"
#include "store_fixture.hpp"

namespace dpiflow::store::testing {
namespace {

// Fork a child that opens the store as coordinator, reports through a pipe, then waits to be killed.
pid_t spawn_holder(const std::string& path, const StageRegistry& registry) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    char ok = 'n';
    try {
      auto s = Store::open(path, Store::Mode::Coordinator, &registry);
      ok = 'y';
      if (write(fds[1], &ok, 1) != 1) _exit(3);
      for (;;) pause();
    } catch (...) {
      if (write(fds[1], &ok, 1) != 1) _exit(3);
      _exit(2);
    }
  }
  close(fds[1]);
  char c = 0;
  ssize_t n = read(fds[0], &c, 1);
  close(fds[0]);
  if (n != 1 || c != 'y') return -1;
  return pid;
}

TEST_F(StoreTest, SecondCoordinatorIsRefusedAndNamesTheHolder) {
  { auto s = coordinator(); }  // create the store first
  pid_t child = spawn_holder(path, registry);
  ASSERT_GT(child, 0);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    coordinator();
    ADD_FAILURE() << "a second coordinator opened the store";
  } catch (const StoreBusy& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("pid " + std::to_string(child)), std::string::npos) << msg;
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("since "), std::string::npos) << msg;
  }
  // At once, not after a timeout.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  EXPECT_NE(CoordinatorLock::holder(path + ".lock").find(std::to_string(child)), std::string::npos);

  // Readers work while the coordinator holds the store.
  {
    auto ro = Store::open(path, Store::Mode::ReadOnly);
    EXPECT_TRUE(ro->status("").empty());
    Reader r(path);
    EXPECT_EQ(r.views().size(), 2u);
  }

  // SIGKILL: no clean-up code runs, the kernel drops the flock with the process.
  kill(child, SIGKILL);
  int st = 0;
  waitpid(child, &st, 0);
  EXPECT_NO_THROW(coordinator());
}

TEST_F(StoreTest, LockIsReleasedWhenTheStoreCloses) {
  {
    auto s = coordinator();
    EXPECT_THROW(coordinator(), StoreBusy);  // in-process too: flock is per open file description
  }
  EXPECT_EQ(CoordinatorLock::holder(path + ".lock"), "");
  auto again = coordinator();
  EXPECT_NE(again, nullptr);
}

TEST_F(StoreTest, ReadOnlyOpenNeverTakesTheLock) {
  { auto s = coordinator(); }
  auto r1 = Store::open(path, Store::Mode::ReadOnly);
  auto r2 = Store::open(path, Store::Mode::ReadOnly);
  EXPECT_NO_THROW(coordinator());
}

TEST_F(StoreTest, ReadOnlyStoreRefusesWrites) {
  { auto s = coordinator(); }
  auto ro = Store::open(path, Store::Mode::ReadOnly);
  EXPECT_THROW(ro->register_campaign(fake_workflow("c", {fake_task(1, 1, 1, 1e-4)})), StoreError);
  std::vector<FinishedTask> none;
  EXPECT_THROW(ro->close_lost_attempts(), StoreError);
  EXPECT_THROW(ro->gc(true), StoreError);
}

// The lock names the holder by its command, not by a global option before it.
TEST(LockCommand, NamesTheSubcommandPastGlobalOptions) {
  EXPECT_EQ(command_name({"/usr/bin/dpiflow", "run", "wf.yaml"}), "dpiflow run");
  EXPECT_EQ(command_name({"dpiflow", "-q", "run", "wf.yaml"}), "dpiflow run");
  EXPECT_EQ(command_name({"./dpiflow", "--quiet", "--log-level", "debug", "gc"}), "dpiflow gc");
  EXPECT_EQ(command_name({"dpiflow", "--log-level=warn", "run", "-q"}), "dpiflow run");
  EXPECT_EQ(command_name({"dpiflow"}), "dpiflow");
  EXPECT_EQ(command_name({}), "?");
}

}  // namespace
}  // namespace dpiflow::store::testing
