#include "engine/run/signals.hpp"

#include <signal.h>

#include <atomic>

namespace dpiflow::run {
namespace {
std::atomic<int> g_stop{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal flag must be lock-free");

extern "C" void on_stop_signal(int sig) {
  g_stop.store(sig);
}
}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: interrupt poll()/waitpid() so we react at once
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

void remove_stop_handlers() {
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
}

int stop_signal() {
  return g_stop.load();
}
bool stop_requested() {
  return g_stop.load() != 0;
}
void request_stop(int sig) {
  g_stop.store(sig);
}
void clear_stop() {
  g_stop.store(0);
}

}  // namespace dpiflow::run
