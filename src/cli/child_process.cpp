#include "cli/child_process.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <stdexcept>

namespace granrheo::cli {

namespace {

std::string signal_text(int signal) {
  switch (signal) {
    case SIGKILL:
      return "SIGKILL";
    case SIGTERM:
      return "SIGTERM";
    case SIGINT:
      return "SIGINT";
    case SIGSEGV:
      return "SIGSEGV";
    case SIGABRT:
      return "SIGABRT";
    case SIGBUS:
      return "SIGBUS";
    case SIGFPE:
      return "SIGFPE";
    case SIGXCPU:
      return "SIGXCPU";
    default:
      return fmt::format("signal {}", signal);
  }
}

ExitStatus status_of(int raw) {
  ExitStatus status;
  if (WIFSIGNALED(raw)) {
    status.exited = false;
    status.code = WTERMSIG(raw);
  } else {
    status.code = WEXITSTATUS(raw);
  }
  return status;
}

}  // namespace

std::string ExitStatus::describe() const {
  return exited ? fmt::format("exit code {}", code) : "killed by " + signal_text(code);
}

pid_t spawn_child(const std::vector<std::string>& argv, const std::string& log) {
  // Everything the child needs is made before fork: between fork and exec only
  // async-signal-safe calls are allowed (the parent may have OpenMP threads).
  std::vector<char*> args;
  for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  // What the child says if exec fails, made here (between fork and exec only async-signal-safe
  // calls are allowed): the path gone or being rewritten, the usual cause being a binary rebuilt
  // while a sweep runs, gets a hint; without a line in the log the point's reason would be a
  // bare exit code 127.
  const std::string exec_failure = fmt::format("granrheo: error: {}{} (", kExecFailure, argv.at(0));
  const std::string missing_end =
      "): was the program rebuilt or removed while it ran? Run the same command again\n";
  const std::string other_end = ")\n";
  const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd < 0) {
    throw std::runtime_error(fmt::format("{}: cannot open the log: {}", log, std::strerror(errno)));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int error = errno;
    ::close(log_fd);
    throw std::runtime_error(fmt::format("cannot start a process: {}", std::strerror(error)));
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGUSR1);
    if (::getppid() != parent) ::_exit(128 + SIGUSR1);  // the parent died before prctl
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    // The parent's handlers do not survive exec, but an ignored signal would.
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::signal(SIGUSR1, SIG_DFL);
    ::execv(args[0], args.data());
    // From here write(2), strlen (async-signal-safe) and strerrorname_np (not listed as such,
    // but in glibc a lookup in a static table).
    const int error = errno;
    const char* error_name = ::strerrorname_np(error);
    if (error_name == nullptr) error_name = "unknown error";
    const std::string& end = (error == ENOENT || error == ETXTBSY) ? missing_end : other_end;
    [[maybe_unused]] ssize_t written =
        ::write(STDERR_FILENO, exec_failure.data(), exec_failure.size());
    written = ::write(STDERR_FILENO, error_name, std::strlen(error_name));
    written = ::write(STDERR_FILENO, end.data(), end.size());
    ::_exit(127);
  }
  ::close(log_fd);
  return pid;
}

std::optional<ExitStatus> poll_child(pid_t pid) {
  int raw = 0;
  const pid_t ended = ::waitpid(pid, &raw, WNOHANG);
  if (ended == 0) return std::nullopt;
  if (ended < 0) return ExitStatus{true, 127};  // not our child any more: nothing to wait for
  return status_of(raw);
}

ExitStatus wait_child(pid_t pid) {
  int raw = 0;
  while (::waitpid(pid, &raw, 0) < 0) {
    if (errno != EINTR) return ExitStatus{true, 127};
  }
  return status_of(raw);
}

std::string self_executable() { return std::filesystem::read_symlink("/proc/self/exe").string(); }

void nap(double seconds) {
  timespec pause{};
  pause.tv_sec = static_cast<time_t>(seconds);
  pause.tv_nsec = static_cast<long>((seconds - static_cast<double>(pause.tv_sec)) * 1e9);
  ::nanosleep(&pause, nullptr);  // EINTR on a signal, whatever SA_RESTART says
}

}  // namespace granrheo::cli
