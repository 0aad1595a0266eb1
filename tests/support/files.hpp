// File helpers shared by the tests that run the binary or write files.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace granrheo::testing {

// The whole file, bytes as they are ("" if it cannot be read).
inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace granrheo::testing
