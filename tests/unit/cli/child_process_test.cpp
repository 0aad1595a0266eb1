// The sweep's child processes (cli/child_process.hpp): a child that cannot be executed says why
// in its log, in the line a sweep reads as the point's reason (sweep::last_error_line).
#include "cli/child_process.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "../../support/files.hpp"
#include "sweep/results.hpp"

namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("granrheo_child_process_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(ChildProcess, AMissingExecutableExits127AndItsLogGivesTheReason) {
  const fs::path dir = scratch("missing");
  const std::string missing = (dir / "no-such-granrheo").string();
  const std::string log = (dir / "point.log").string();
  const pid_t pid = granrheo::cli::spawn_child({missing, "run"}, log);
  const granrheo::cli::ExitStatus status = granrheo::cli::wait_child(pid);
  EXPECT_TRUE(status.exited);
  EXPECT_EQ(status.code, 127);
  EXPECT_EQ(granrheo::sweep::last_error_line(log),
            std::string(granrheo::cli::kExecFailure) + missing +
                " (ENOENT): was the program rebuilt or removed while it ran? Run the same "
                "command again");
  fs::remove_all(dir);
}

TEST(ChildProcess, AnExecutableRunsWithItsArgumentsAndItsOutputInTheLog) {
  const fs::path dir = scratch("sh");
  const std::string log = (dir / "point.log").string();
  const pid_t pid = granrheo::cli::spawn_child({"/bin/sh", "-c", "echo started; exit 3"}, log);
  const granrheo::cli::ExitStatus status = granrheo::cli::wait_child(pid);
  EXPECT_TRUE(status.exited);
  EXPECT_EQ(status.code, 3);
  EXPECT_EQ(granrheo::testing::read_file(log), "started\n");
  fs::remove_all(dir);
}

}  // namespace
