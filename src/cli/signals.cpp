#include "cli/signals.hpp"

#include <csignal>

namespace granrheo::cli {

namespace {

std::atomic<int> received{0};
std::atomic<int> user_requests{0};  // SIGINT and SIGTERM so far
std::atomic<bool> escalate{true};
static_assert(std::atomic<int>::is_always_lock_free, "the handler needs a lock-free flag");

extern "C" void record_stop(int signal) {
  // A second SIGINT or SIGTERM: the default action (terminate) now, without a checkpoint.
  // SIGUSR1, the stop a sweep forwards to its points, never counts: a scheduler that signals
  // every process of a job (Slurm's scancel) must not turn the forwarded stop into a kill.
  if (signal != SIGUSR1 && user_requests.fetch_add(1) >= 1 && escalate.load()) {
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  int expected = 0;
  received.compare_exchange_strong(expected, signal);
}

}  // namespace

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = record_stop;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // interrupted write() and read() calls resume
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGUSR1, &action, nullptr);
  std::signal(SIGXFSZ, SIG_IGN);
}

const std::atomic<int>& stop_signal() { return received; }

void never_escalate() { escalate.store(false); }

int stop_exit_code(int signal) { return 128 + signal; }

const char* signal_name(int signal) {
  switch (signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGUSR1:
      return "SIGUSR1";
    default:
      return "a signal";
  }
}

}  // namespace granrheo::cli
