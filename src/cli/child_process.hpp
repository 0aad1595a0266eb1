// Child processes for the sweep: each point of a sweep runs as its own process, so that a crash,
// a kill or a blow-up loses that point alone.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace granrheo::cli {

struct ExitStatus {
  bool exited = true;  // false: ended by a signal
  int code = 0;        // exit code, or the signal's number
  // The shell's convention: the exit code, or 128 + signal.
  int exit_code() const { return exited ? code : 128 + code; }
  // "exit code 2", "killed by SIGKILL".
  std::string describe() const;
};

// Starts `argv` (argv[0] the executable's path) with stdin from /dev/null and stdout and stderr
// appended to `log`. The child gets its own process group, so that a terminal's Ctrl-C reaches
// only the parent, which forwards the stop (SIGUSR1: cli/signals.hpp); and it gets SIGUSR1 when
// the parent dies. Throws std::runtime_error when the process cannot be created; when it is
// created but argv[0] cannot be executed, the child writes the line "granrheo: error:
// <kExecFailure><path> (<errno name>)...", which sweep::last_error_line reads as the reason, to
// `log` and exits with code 127.
pid_t spawn_child(const std::vector<std::string>& argv, const std::string& log);

// How the reason of a child that could not be executed begins.
inline constexpr std::string_view kExecFailure = "cannot execute ";

// The child's exit status once it has ended; nullopt while it runs.
std::optional<ExitStatus> poll_child(pid_t pid);

// Blocks until the child ends.
ExitStatus wait_child(pid_t pid);

// This executable's path (/proc/self/exe).
std::string self_executable();

// Sleeps `seconds`, returning early when a signal arrives.
void nap(double seconds);

}  // namespace granrheo::cli
