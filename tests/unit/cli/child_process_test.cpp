// The sweep's child processes (cli/child_process.hpp): a child that cannot be executed says why
// in its log, which is what a sweep records as the point's reason.
#include "cli/child_process.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "../../support/files.hpp"

namespace {

namespace fs = std::filesystem;

TEST(ChildProcess, AMissingExecutableExits127AndSaysWhyInItsLog) {
  const fs::path dir = fs::temp_directory_path() / "granrheo_child_process_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string missing = (dir / "no-such-granrheo").string();
  const std::string log = (dir / "point.log").string();
  const pid_t pid = granrheo::cli::spawn_child({missing, "run"}, log);
  const granrheo::cli::ExitStatus status = granrheo::cli::wait_child(pid);
  EXPECT_TRUE(status.exited);
  EXPECT_EQ(status.code, 127);
  const std::string text = granrheo::testing::read_file(log);
  EXPECT_NE(text.find("granrheo: error: cannot execute " + missing + " (ENOENT)"),
            std::string::npos)
      << text;
  fs::remove_all(dir);
}

TEST(ChildProcess, AnExecutableRunsWithItsArgumentsAndItsOutputInTheLog) {
  const fs::path dir = fs::temp_directory_path() / "granrheo_child_process_test_sh";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string log = (dir / "point.log").string();
  const pid_t pid = granrheo::cli::spawn_child({"/bin/sh", "-c", "echo started; exit 3"}, log);
  const granrheo::cli::ExitStatus status = granrheo::cli::wait_child(pid);
  EXPECT_TRUE(status.exited);
  EXPECT_EQ(status.code, 3);
  EXPECT_EQ(granrheo::testing::read_file(log), "started\n");
  fs::remove_all(dir);
}

}  // namespace
