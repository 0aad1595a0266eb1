// Running the granrheo binary from a test, as a user runs it.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "files.hpp"

namespace granrheo::testing {

struct CliResult {
  int exit_code = -1;
  std::string stdout_text;
  std::string stderr_text;
};

// ctest runs each test case as its own process, side by side: every path carries the case's name.
inline std::string test_id() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string id = std::string(info->test_suite_name()) + "_" + info->name();
  std::replace(id.begin(), id.end(), '/', '_');
  return id;
}

// A fresh (removed) path in the temporary directory, named after the test case.
inline std::filesystem::path scratch(const std::string& prefix, const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / (prefix + "_" + test_id() + "_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

// `binary arguments`, its exit code and what it wrote on stdout and stderr.
inline CliResult run_binary(const std::string& binary, const std::string& prefix,
                            const std::string& arguments) {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / (prefix + "_" + test_id() + ".out");
  const fs::path err = fs::temp_directory_path() / (prefix + "_" + test_id() + ".err");
  const std::string command =
      binary + " " + arguments + " > " + out.string() + " 2> " + err.string();
  const int status = std::system(command.c_str());
  CliResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.stdout_text = read_file(out);
  result.stderr_text = read_file(err);
  return result;
}

}  // namespace granrheo::testing
