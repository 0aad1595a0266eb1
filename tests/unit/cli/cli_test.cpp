// The granrheo command as a user runs it: a small default run, bit-identical output for any
// thread count, and each kind of bad input answered by one line and exit code 2 with nothing
// created in the output directory.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../../support/files.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int exit_code = -1;
  std::string stderr_text;
};

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("granrheo_cli_test_" + name);
  fs::remove_all(dir);
  return dir;
}

using granrheo::testing::read_file;

Result granrheo(const std::string& arguments, const fs::path& stderr_path) {
  const std::string command =
      std::string(GRANRHEO_BINARY) + " " + arguments + " 2> " + stderr_path.string();
  const int status = std::system(command.c_str());
  Result result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.stderr_text = read_file(stderr_path);
  return result;
}

// A small version of the default job: 3D, the paper's mixture and phi, a quarter cycle.
const std::string kSmallRun =
    "run --quiet --set system.n=400 --set shear.cycles=0.25 --set shear.transient_cycles=0 "
    "--set shear.omega=0.1";

TEST(Cli, VersionAndHelp) {
  const fs::path dir = scratch("help");
  fs::create_directories(dir);
  EXPECT_EQ(granrheo("--version > " + (dir / "out").string(), dir / "err").exit_code, 0);
  EXPECT_NE(read_file(dir / "out").find("granrheo"), std::string::npos);
  EXPECT_EQ(granrheo("run --help > " + (dir / "out").string(), dir / "err").exit_code, 0);
  EXPECT_NE(read_file(dir / "out").find("--set"), std::string::npos);
}

TEST(Cli, SmallRunWritesTheOutputFiles) {
  const fs::path dir = scratch("small");
  const fs::path err = fs::temp_directory_path() / "granrheo_cli_small.err";
  ASSERT_EQ(granrheo(kSmallRun + " --out " + dir.string(), err).exit_code, 0);
  const std::string csv = read_file(dir / "timeseries.csv");
  EXPECT_EQ(csv.rfind("step,t,cycle,transient,gamma,gamma_dot,S,S_el,S_dis,S_kin,P,Z", 0), 0u);
  const auto summary = nlohmann::json::parse(read_file(dir / "summary.json"));
  // A quarter period of 2 pi / 0.1 at dt = 0.2: ceil(78.54) = 79 steps.
  EXPECT_EQ(summary["steps"].get<int>(), 79);
  for (const char* key : {"wall_time_s", "steps_per_s", "particle_steps_per_s", "S_max_last_cycle",
                          "S_min_last_cycle"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  // The resolved config reproduces the run bit for bit.
  const fs::path again = scratch("small_again");
  ASSERT_EQ(
      granrheo("run --quiet " + (dir / "config.toml").string() + " --out " + again.string(), err)
          .exit_code,
      0);
  EXPECT_EQ(read_file(again / "timeseries.csv"), csv);
}

// The stability check before the first step (integrate/stability.hpp): a packing of the paper's
// 3D mixture at phi = 0.67 (400 grains here; 4000 in docs/physics.md) has a stiffest contact
// mode with c dt ~ 1.39 at dt = 0.2 (lambda ~ 6.9), above the predictor's limit (0.952) and
// below that of one correction (1.825).
TEST(Cli, WarnsWhenTheIntegratorIsUnstableOnThePacking) {
  const fs::path corrected = scratch("stable");
  const fs::path predictor = scratch("unstable");
  const fs::path err = fs::temp_directory_path() / "granrheo_cli_stability.err";
  ASSERT_EQ(granrheo(kSmallRun + " --out " + corrected.string(), err).exit_code, 0);
  EXPECT_EQ(read_file(err).find("unstable"), std::string::npos);
  const auto stable = nlohmann::json::parse(read_file(corrected / "summary.json"))["stability"];
  EXPECT_EQ(stable["verdict"], "estimated stable");
  EXPECT_GT(stable["damping_dt_lower_bound"].get<double>(), 0.95);
  EXPECT_LT(stable["damping_dt_lower_bound"].get<double>(),
            stable["damping_dt_limit"].get<double>());

  ASSERT_EQ(
      granrheo(kSmallRun + " --set integrator.velocity_corrections=0 --out " + predictor.string(),
               err)
          .exit_code,
      0);
  // A warning, even with --quiet, naming the remedy.
  EXPECT_NE(read_file(err).find("unstable on this packing"), std::string::npos);
  EXPECT_NE(read_file(err).find("velocity_corrections = 1"), std::string::npos);
  const auto unstable = nlohmann::json::parse(read_file(predictor / "summary.json"))["stability"];
  EXPECT_EQ(unstable["verdict"], "unstable");
  // The same packing: the same contacts and bounds; only the scheme's limit differs.
  EXPECT_EQ(unstable["eigenvalue_lower_bound"], stable["eigenvalue_lower_bound"]);
  EXPECT_LT(unstable["damping_dt_limit"].get<double>(), 1.0);
}

TEST(Cli, OutputIsIdenticalForOneAndTwoThreads) {
  const fs::path one = scratch("threads1");
  const fs::path two = scratch("threads2");
  const fs::path err = fs::temp_directory_path() / "granrheo_cli_threads.err";
  ASSERT_EQ(granrheo(kSmallRun + " --threads 1 --out " + one.string(), err).exit_code, 0);
  ASSERT_EQ(granrheo(kSmallRun + " --threads 2 --out " + two.string(), err).exit_code, 0);
  EXPECT_EQ(read_file(one / "timeseries.csv"), read_file(two / "timeseries.csv"));
}

// The thread count a run chose (summary.json), with the environment `environment` (env(1)
// arguments) and the extra arguments `arguments`.
int threads_chosen(const std::string& environment, const std::string& arguments) {
  const fs::path dir = scratch("threads_default");
  const fs::path err = fs::temp_directory_path() / "granrheo_cli_threads_default.err";
  const std::string command = "env " + environment + " " + std::string(GRANRHEO_BINARY) + " " +
                              kSmallRun + " " + arguments + " --out " + dir.string() + " 2> " +
                              err.string();
  const int status = std::system(command.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_file(err);
  return nlohmann::json::parse(read_file(dir / "summary.json"))["threads"].get<int>();
}

// Without --threads and OMP_NUM_THREADS a single sample under 3000 grains runs on one thread
// (two are slower there, docs/performance.md); either setting is obeyed.
TEST(Cli, SmallSingleSampleDefaultsToOneThread) {
  EXPECT_EQ(threads_chosen("-u OMP_NUM_THREADS", ""), 1);
  EXPECT_EQ(threads_chosen("-u OMP_NUM_THREADS", "--threads 2"), 2);
  EXPECT_EQ(threads_chosen("OMP_NUM_THREADS=2", ""), 2);
}

// The column `name` of a timeseries.csv row, as a number.
double column(const std::string& csv, int row, const std::string& name) {
  std::istringstream lines(csv);
  std::string header, line;
  std::getline(lines, header);
  for (int r = 0; r <= row; ++r) std::getline(lines, line);
  auto split = [](const std::string& text) {
    std::vector<std::string> fields;
    std::stringstream stream(text);
    for (std::string field; std::getline(stream, field, ',');) fields.push_back(field);
    return fields;
  };
  const auto names = split(header);
  const auto values = split(line);
  const auto at = std::find(names.begin(), names.end(), name) - names.begin();
  return std::stod(values.at(static_cast<std::size_t>(at)));
}

// An ensemble of two samples (seeds 1 and 2): each keeps its own series, the top-level series is
// their mean row by row (paper eq. 7's ensemble average), and all of it is the same for one and
// two threads.
TEST(Cli, EnsembleOfTwoAveragesSamplesAndIgnoresThreadCount) {
  const std::string ensemble = kSmallRun + " --set ensemble.samples=2 --set system.seed=1";
  const fs::path one = scratch("ensemble1");
  const fs::path two = scratch("ensemble2");
  const fs::path err = fs::temp_directory_path() / "granrheo_cli_ensemble.err";
  ASSERT_EQ(granrheo(ensemble + " --threads 1 --out " + one.string(), err).exit_code, 0);
  ASSERT_EQ(granrheo(ensemble + " --threads 2 --out " + two.string(), err).exit_code, 0);
  for (const char* file :
       {"timeseries.csv", "sample-0/timeseries.csv", "sample-1/timeseries.csv", "analysis.csv"}) {
    EXPECT_EQ(read_file(one / file), read_file(two / file)) << file;
  }
  // Sample 0 is the single run with seed 1.
  const fs::path single = scratch("ensemble_single");
  ASSERT_EQ(granrheo(kSmallRun + " --set system.seed=1 --out " + single.string(), err).exit_code,
            0);
  EXPECT_EQ(read_file(single / "timeseries.csv"), read_file(one / "sample-0/timeseries.csv"));
  const std::string mean = read_file(one / "timeseries.csv");
  const std::string first = read_file(one / "sample-0/timeseries.csv");
  const std::string second = read_file(one / "sample-1/timeseries.csv");
  for (int row : {0, 10, 20}) {
    for (const char* name : {"S", "S_el", "P", "Z"}) {
      // (a + b) / 2 in double precision, as written with 17 digits: equal to 1 ulp.
      const double expected = (column(first, row, name) + column(second, row, name)) / 2.0;
      EXPECT_NEAR(column(mean, row, name), expected, 1e-15 * std::abs(expected)) << name;
    }
  }
  EXPECT_NE(column(first, 20, "S"), column(second, 20, "S"));  // two different packings
}

// dt = 1.4 is just inside the leapfrog limit 2/sqrt(2k) = 1.414 of one contact but far beyond
// that of a packed grain with ~7 contacts (omega ~ sqrt(14 k/m), limit ~0.5): the run must
// stop with a message and keep the rows written before.
TEST(Cli, BlowUpStopsWithMessageAndKeepsRows) {
  const fs::path dir = scratch("blowup");
  const fs::path err = fs::temp_directory_path() / "granrheo_cli_blowup.err";
  const Result result = granrheo(
      "run --quiet --set system.n=400 --set integrator.dt=1.4 --set shear.omega=0.1 "
      "--set shear.cycles=0.5 --set shear.transient_cycles=0 --out " +
          dir.string(),
      err);
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.stderr_text.find("blew up"), std::string::npos) << result.stderr_text;
  const std::string csv = read_file(dir / "timeseries.csv");
  EXPECT_GE(std::count(csv.begin(), csv.end(), '\n'), 2) << csv;
  EXPECT_EQ(csv.back(), '\n');
}

struct BadInput {
  std::string name;
  std::string arguments;
  std::string expected_in_message;
};

class CliBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(CliBadInput, OneLineExitTwoNothingCreated) {
  // ctest runs the cases side by side: each gets its own paths.
  const fs::path dir = scratch("bad_" + GetParam().name);
  const fs::path err = fs::temp_directory_path() / ("granrheo_cli_bad_" + GetParam().name + ".err");
  const Result result = granrheo(GetParam().arguments + " --out " + dir.string(), err);
  EXPECT_EQ(result.exit_code, 2) << result.stderr_text;
  EXPECT_NE(result.stderr_text.find(GetParam().expected_in_message), std::string::npos)
      << result.stderr_text;
  EXPECT_EQ(std::count(result.stderr_text.begin(), result.stderr_text.end(), '\n'), 1)
      << result.stderr_text;
  EXPECT_FALSE(fs::exists(dir));
}

// Per process: ctest runs the cases as separate processes at the same time.
const fs::path kBadToml =
    fs::temp_directory_path() / ("granrheo_cli_bad_" + std::to_string(getpid()) + ".toml");

INSTANTIATE_TEST_SUITE_P(
    Kinds, CliBadInput,
    ::testing::Values(BadInput{"unknown_key", "run --set system.nn=10", "system.nn"},
                      BadInput{"wrong_type", "run --set system.n=abc", "system.n"},
                      BadInput{"phi_range", "run --set system.phi=1.5", "system.phi"},
                      BadInput{"dt_unstable", "run --set integrator.dt=2.0", "integrator.dt"},
                      BadInput{"omega_zero", "run --set shear.omega=0", "shear.omega"},
                      BadInput{"too_few_grains", "run --set system.n=8", "system.n"},
                      BadInput{"missing_file", "run /nonexistent/config.toml",
                               "/nonexistent/config.toml"},
                      BadInput{"directory", "run /tmp", "/tmp"},
                      BadInput{"threads_zero", "run --threads 0", "--threads"},
                      BadInput{"malformed_toml", "run " + kBadToml.string(), kBadToml.string()}),
    [](const ::testing::TestParamInfo<BadInput>& info) { return info.param.name; });

// Written once before the suite: malformed TOML.
const bool kBadTomlWritten = [] {
  std::ofstream(kBadToml) << "[system\nn = 3\n";
  return true;
}();

}  // namespace
