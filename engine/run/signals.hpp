// SIGINT/SIGTERM during a run: the handler only sets a flag; the scheduler sees it within one poll interval
// (<= 50 ms), stops submitting, kills its workers, records their attempts cancelled and exits 130.
#pragma once

namespace dpiflow::run {

// Install the handlers (no SA_RESTART, so a blocking poll() returns at once). Idempotent.
void install_stop_handlers();
// Restore the default dispositions.
void remove_stop_handlers();
// The signal that asked us to stop (0 = none).
int stop_signal();
bool stop_requested();
// For tests: ask to stop as if a signal came, or reset.
void request_stop(int sig);
void clear_stop();

}  // namespace dpiflow::run
