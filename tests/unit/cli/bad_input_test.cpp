// Bad input as a user meets it: the granrheo binary given a bad config file, a bad `--set` or a
// bad command line must answer with exactly one line on stderr, "granrheo: error: ...", naming
// the key or file, exit with code 2 and create nothing in the output directory. The config layer
// has the full table (tests/unit/io/config_test.cpp); this is a representative subset of every
// kind, run end to end.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../../support/files.hpp"

namespace {

namespace fs = std::filesystem;

struct CliBadInputCase {
  std::string name;
  // When not empty, written to a file that is given as the config (the first argument of `run`).
  std::string toml;
  std::string arguments;  // after `run [FILE]`; `--out DIR` is always appended
  std::string expected;   // must appear in the error line
};

void PrintTo(const CliBadInputCase& c, std::ostream* os) { *os << c.name; }

// ctest runs every case as its own process, side by side: each gets its own scratch folder.
fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("granrheo_bad_input_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

using granrheo::testing::read_file;

class BadInputCli : public testing::TestWithParam<CliBadInputCase> {
 protected:
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  fs::path dir_;
};

TEST_P(BadInputCli, OneLineExitCodeTwoNothingWritten) {
  const CliBadInputCase& c = GetParam();
  dir_ = scratch(c.name);
  std::string config;
  if (!c.toml.empty()) {
    config = (dir_ / "config.toml").string();
    std::ofstream(config, std::ios::binary) << c.toml;
  }
  const fs::path out = dir_ / "out";
  const fs::path err = dir_ / "stderr.txt";
  const std::string command = std::string(GRANRHEO_BINARY) + " run --quiet " + config + " " +
                              c.arguments + " --out " + out.string() + " > /dev/null 2> " +
                              err.string();
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << command;
  const std::string text = read_file(err);
  EXPECT_EQ(WEXITSTATUS(status), 2) << command << "\n" << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_EQ(text.rfind("granrheo: error: ", 0), 0u) << text;
  EXPECT_NE(text.find(c.expected), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out)) << "bad input must be refused before anything is written";
}

const CliBadInputCase kCases[] = {
    // A wrong type in the file, and the same through --set.
    {"n_string_in_file", "[system]\nn = \"400\"\n", "",
     "system.n: expected an integer, got string"},
    {"phi_string_in_file", "[system]\nphi = \"dense\"\n", "", "system.phi: expected a number"},
    {"diameters_scalar_in_file", "[system]\ndiameters = 1.0\n", "",
     "system.diameters: expected an array of numbers"},
    {"protocol_number_in_file", "[shear]\nprotocol = 1\n", "", "shear.protocol: expected a string"},
    {"omega_word_set", "", "--set shear.omega=fast", "shear.omega: expected a number, got string"},
    {"samples_float_set", "", "--set ensemble.samples=2.5",
     "ensemble.samples: expected an integer"},
    // Out of range.
    {"phi_zero_set", "", "--set system.phi=0", "system.phi: expected 0 < phi < 1"},
    {"phi_one_in_file", "[system]\nphi = 1.0\n", "", "system.phi: expected 0 < phi < 1"},
    {"n_one_set", "", "--set system.n=1", "system.n: expected 2 <= n"},
    {"dt_zero_set", "", "--set integrator.dt=0", "integrator.dt"},
    {"dt_unstable_in_file", "[integrator]\ndt = 1.5\n", "", "leapfrog stability limit"},
    {"omega_zero_set", "", "--set shear.omega=0", "shear.omega: expected a finite omega > 0"},
    {"gamma0_negative_set", "", "--set shear.gamma0=-1", "shear.gamma0"},
    {"eta_negative_in_file", "[contact]\neta = -1.0\n", "", "contact.eta"},
    {"diameters_empty_set", "", "--set system.diameters=[]", "system.diameters"},
    {"diameters_negative_in_file", "[system]\ndiameters = [0.5, -1.0]\n", "",
     "system.diameters[1]"},
    {"too_many_steps_set", "", "--set shear.cycles=1e15 --set shear.transient_cycles=0",
     "shear.cycles: expected a protocol of at most 2^53 steps"},
    // Unknown keys and sections, with suggestions.
    {"unknown_key_in_file", "[shear]\ngama0 = 1.0\n", "", "did you mean 'shear.gamma0'?"},
    {"unknown_section_in_file", "[sytem]\nn = 400\n", "", "did you mean 'system'?"},
    {"unknown_key_set", "", "--set system.nn=10", "did you mean 'system.n'?"},
    {"unknown_section_set", "", "--set sheer.omega=1", "did you mean 'shear'?"},
    // Malformed TOML: the file, line and column.
    {"malformed_header", "[system\nn = 3\n", "", "config.toml:1:"},
    {"malformed_value", "[system]\nn = = 3\n", "", "config.toml:2:"},
    {"newline_in_key", "[system]\n\"a\\nb\" = 1\n", "", "unknown key 'system.a\\nb'"},
    // 50000 parts once overflowed the stack inside toml++ (exit by SIGSEGV).
    {"deep_dotted_key",
     [] {
       std::string key = "[system]\na";
       for (int i = 0; i < 50000; ++i) key += ".a";
       return key + " = 1\n";
     }(),
     "", "config.toml:2: a dotted key or table header of more than 256 parts"},
    // Files that are not configs.
    {"missing_file", "", "/nonexistent/granrheo.toml", "/nonexistent/granrheo.toml: no such file"},
    {"directory", "", "/", "/: is a directory"},
    // The command line itself.
    {"threads_zero", "", "--threads 0", "--threads"},
    {"unknown_option", "", "--bogus", "--bogus"},
};

INSTANTIATE_TEST_SUITE_P(Cases, BadInputCli, testing::ValuesIn(kCases),
                         [](const testing::TestParamInfo<CliBadInputCase>& info) {
                           return info.param.name;
                         });

}  // namespace
