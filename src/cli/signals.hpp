// SIGINT and SIGTERM as a request to stop: the handler only records the signal (an atomic
// store, async-signal-safe); the run loop looks at the flag once per step, finishes the step,
// writes a checkpoint and returns. A second SIGINT or SIGTERM ends the process at once. SIGUSR1
// asks the same stop but never ends the process: the sweep forwards it to its points, which a
// scheduler may also have signalled itself.
#pragma once

#include <atomic>

namespace granrheo::cli {

// Installs the handlers (idempotent) and ignores SIGXFSZ, so that exceeding a file size limit
// is a write error with a message instead of a kill.
void install_stop_handlers();

// From now on a second SIGINT or SIGTERM is a stop request like the first: for a sweep's point,
// which a scheduler may signal twice (srun forwards its SIGTERM to a step that slurmstepd
// signals as well) and whose stop its sweep manages.
void never_escalate();

// 0, or the number of the first signal received.
const std::atomic<int>& stop_signal();

// The exit code of a run stopped by `signal`: 128 + signal (130 for SIGINT, 143 for SIGTERM,
// 138 for SIGUSR1).
int stop_exit_code(int signal);

// "SIGINT", "SIGTERM", or "a signal".
const char* signal_name(int signal);

}  // namespace granrheo::cli
