// Every protocol end to end, as a user runs it, against values derived from the equations:
// `granrheo model --model kelvin-voigt` (S = G gamma + eta gamma_dot, paper eq. (8)) under each
// strain protocol, the DEM at rest and under steady shear, and the run directory's lock, the
// memory estimate and bad input per protocol.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../../support/cli.hpp"
#include "../../support/files.hpp"

namespace {

namespace fs = std::filesystem;
using granrheo::testing::read_file;

using Result = granrheo::testing::CliResult;

fs::path scratch(const std::string& name) {
  return granrheo::testing::scratch("granrheo_protocols_test", name);
}

Result granrheo(const std::string& arguments) {
  return granrheo::testing::run_binary(GRANRHEO_BINARY, "granrheo_protocols_test", arguments);
}

nlohmann::json summary_of(const fs::path& dir) {
  return nlohmann::json::parse(read_file(dir / "summary.json"));
}

constexpr double kG = 0.02, kEta = 0.06;
const std::string kKelvinVoigt =
    "model --quiet --model kelvin-voigt --set model.G=0.02 --set model.eta=0.06 ";

// Steady shear of Kelvin-Voigt at G = 0: S = eta gamma_dot exactly, at every row.
TEST(ModelProtocols, SteadyKelvinVoigtIsViscous) {
  const fs::path dir = scratch("steady");
  const Result r = granrheo(
      "model --quiet --model kelvin-voigt --set model.G=0 --set model.eta=0.06 "
      "--set shear.protocol=steady --set shear.rate=1e-3 --set shear.strain=1 "
      "--set shear.transient_strain=0.2 --out " +
      dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const auto flow = summary_of(dir)["analysis"]["flow"];
  EXPECT_NEAR(flow["S_mean"].get<double>(), kEta * 1e-3, 1e-6 * kEta * 1e-3);
  EXPECT_NEAR(flow["S_stderr"].get<double>(), 0.0, 1e-15);  // a constant stress
  EXPECT_EQ(flow["rate"].get<double>(), 1e-3);
  EXPECT_NEAR(flow["strain_measured"].get<double>(), 0.8, 1e-3);  // after the transient 0.2
}

// Step strain: after the ramp the strain is held at gamma0 and gamma_dot = 0, so S = G gamma0:
// G(t) = G at every row of the hold, the residual G gamma0.
TEST(ModelProtocols, RelaxationKelvinVoigtHoldsGGamma0) {
  const fs::path dir = scratch("relaxation");
  const Result r = granrheo(kKelvinVoigt +
                            "--set shear.protocol=relaxation --set shear.gamma0=0.05 "
                            "--set shear.ramp_time=10 --set shear.duration=200 --out " +
                            dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const auto relaxation = summary_of(dir)["analysis"]["relaxation"];
  EXPECT_NEAR(relaxation["S_residual"].get<double>(), kG * 0.05, 1e-6 * kG * 0.05);
  EXPECT_NEAR(relaxation["G_residual"].get<double>(), kG, 1e-6 * kG);
  const std::string curve = read_file(dir / "relaxation.csv");
  ASSERT_EQ(curve.substr(0, curve.find('\n')), "t_since_ramp,gamma,S,G");
  std::size_t rows = 0;
  for (std::size_t at = curve.find('\n') + 1; at < curve.size(); at = curve.find('\n', at) + 1) {
    const std::string line = curve.substr(at, curve.find('\n', at) - at);
    const double g = std::stod(line.substr(line.rfind(',') + 1));
    // The first row of the hold lies at the ramp's end, where the rate is the mean of its two
    // sides (gamma0 / ramp_time / 2): S = G gamma0 + eta gamma0 / (2 ramp_time) there.
    const double expected = rows == 0 ? kG + kEta / (2.0 * 10.0) : kG;
    EXPECT_NEAR(g, expected, 1e-6 * expected) << line;
    ++rows;
  }
  EXPECT_GT(rows, 100u);
}

// A ramp of three steps of dt = 0.2: 3 x 0.2 is 0.6000000000000001 in doubles, a hair past the
// kink at t = 0.6, and still the step on the kink gets the mean rate (gamma0 / ramp_time / 2):
// S = G gamma0 + eta gamma0 / (2 ramp_time) with G = eta = 1, gamma0 = 0.01.
TEST(ModelProtocols, RampEndOnAStepThatMissesItByAnUlp) {
  const fs::path dir = scratch("kink");
  const Result r = granrheo(
      "model --quiet --model kelvin-voigt --set model.G=1 --set model.eta=1 "
      "--set shear.protocol=relaxation --set shear.gamma0=0.01 --set shear.ramp_time=0.6 "
      "--set shear.duration=1 --set output.every=1 --out " +
      dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const std::string csv = read_file(dir / "timeseries.csv");
  std::size_t at = 0;
  for (int line = 0; line < 4; ++line) at = csv.find('\n', at) + 1;  // header, steps 0 to 2
  const std::string row = csv.substr(at, csv.find('\n', at) - at);
  ASSERT_EQ(row.substr(0, 2), "3,") << row;
  // gamma_dot is the sixth column, S the seventh.
  std::vector<std::string> fields;
  for (std::size_t begin = 0, end; begin <= row.size(); begin = end + 1) {
    end = std::min(row.find(',', begin), row.size());
    fields.push_back(row.substr(begin, end - begin));
  }
  EXPECT_NEAR(std::stod(fields[5]), 0.01 / 0.6 / 2.0, 1e-15) << row;
  EXPECT_NEAR(std::stod(fields[6]), 0.01 + 0.01 / 1.2, 1e-12) << row;
}

// Each point of a sweep: G' = G and G'' = eta omega (paper eq. (8) under gamma0 (1 - cos)).
void check_sweep(const std::string& settings, const std::string& name) {
  const fs::path dir = scratch(name);
  const Result r = granrheo(kKelvinVoigt + settings + " --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const auto points = summary_of(dir)["analysis"]["points"];
  ASSERT_EQ(points.size(), 3u);
  for (const auto& point : points) {
    const double omega = point["omega"].get<double>();
    EXPECT_EQ(point["cycles"].get<int>(), 2) << point;
    EXPECT_NEAR(point["G_storage"].get<double>(), kG, 1e-6 * kG) << point;
    EXPECT_NEAR(point["G_loss"].get<double>(), kEta * omega, 1e-6 * kEta * omega) << point;
  }
  // analysis.csv: one row per point.
  const std::string csv = read_file(dir / "analysis.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4) << csv;
  EXPECT_EQ(csv.substr(0, 25), "label,point,gamma0,omega,");
}

TEST(ModelProtocols, AmplitudeSweepPointsAreKelvinVoigt) {
  check_sweep(
      "--set shear.protocol=amplitude-sweep --set shear.gamma0_min=1e-3 --set shear.gamma0_max=1 "
      "--set shear.points=3 --set shear.omega=0.1 --set shear.cycles=3 "
      "--set shear.transient_cycles=1",
      "amplitude");
}

TEST(ModelProtocols, FrequencySweepPointsAreKelvinVoigt) {
  check_sweep(
      "--set shear.protocol=frequency-sweep --set shear.omega_max=0.1 --set shear.omega_min=0.01 "
      "--set shear.points=3 --set shear.gamma0=0.1 --set shear.cycles=3 "
      "--set shear.transient_cycles=1",
      "frequency");
}

const std::string kSmallDem = "run --quiet --threads 1 --set system.n=300 ";

// At rest (gamma0 = 0) a jammed packing keeps its residual stress: the run completes with the
// time averages of its stresses instead of moduli.
TEST(DemProtocols, RestRunsAndReportsTimeAverages) {
  const fs::path dir = scratch("rest");
  const Result r = granrheo(
      kSmallDem + "--set shear.gamma0=0 --set shear.omega=0.1 --set shear.cycles=2 --out " +
      dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const auto rest = summary_of(dir)["analysis"]["rest"];
  EXPECT_TRUE(std::isfinite(rest["S_mean"].get<double>()));
  EXPECT_GT(rest["P_mean"].get<double>(), 0.0);  // phi = 0.67 > phi_J: a positive pressure
  EXPECT_GE(rest["S_stderr"].get<double>(), 0.0);
}

// Steady shear of the DEM: gamma = rate t in every row, a flow-curve point with its error.
TEST(DemProtocols, SteadyWritesAFlowCurvePoint) {
  const fs::path dir = scratch("steady");
  const Result r = granrheo(kSmallDem +
                            "--set shear.protocol=steady --set shear.rate=0.01 "
                            "--set shear.strain=1 --set shear.transient_strain=0.3 --out " +
                            dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const auto flow = summary_of(dir)["analysis"]["flow"];
  EXPECT_GT(flow["S_mean"].get<double>(), 0.0);  // sheared forwards: a positive shear stress
  EXPECT_GT(flow["S_stderr"].get<double>(), 0.0);
  EXPECT_LT(flow["S_stderr"].get<double>(), flow["S_mean"].get<double>());
  for (const char* key : {"S_el_mean", "S_dis_mean", "S_kin_mean", "P_mean", "Z_mean"}) {
    EXPECT_TRUE(flow.contains(key)) << key;
  }
  // S = S_el + S_dis + S_kin holds row by row, so for the means too (to round-off).
  EXPECT_NEAR(flow["S_mean"].get<double>(),
              flow["S_el_mean"].get<double>() + flow["S_dis_mean"].get<double>() +
                  flow["S_kin_mean"].get<double>(),
              1e-12);
}

// An ensemble under steady shear: each sample has its flow-curve point, and the ensemble's is
// that of the mean rows, whose time average is the mean of the samples' (the same rows), to
// round-off.
TEST(DemProtocols, SteadyEnsembleAveragesTheSamples) {
  const fs::path dir = scratch("ensemble");
  const Result r = granrheo(
      "run --quiet --threads 2 --set system.n=300 --set ensemble.samples=2 "
      "--set shear.protocol=steady --set shear.rate=0.02 --set shear.strain=0.6 "
      "--set shear.transient_strain=0.2 --out " +
      dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const auto analysis = summary_of(dir)["analysis"];
  ASSERT_EQ(analysis["samples"].size(), 2u);
  for (const char* key : {"S_mean", "P_mean", "Z_mean", "S_el_mean"}) {
    const double mean = 0.5 * (analysis["samples"][0][key].get<double>() +
                               analysis["samples"][1][key].get<double>());
    EXPECT_NEAR(analysis["flow"][key].get<double>(), mean, 1e-12 * std::abs(mean) + 1e-18) << key;
  }
  EXPECT_NE(analysis["samples"][0]["S_mean"], analysis["samples"][1]["S_mean"]);
  const std::string csv = read_file(dir / "analysis.csv");
  EXPECT_NE(csv.find("\nsample-0,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nsample-1,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nensemble,"), std::string::npos) << csv;
  EXPECT_TRUE(fs::exists(dir / "sample-1" / "timeseries.csv"));
}

// A run directory is locked for the run's life: a second run into it is refused up front, with
// one line naming the holder, and writes nothing.
TEST(RunDirectoryLock, SecondRunIsRefused) {
  const fs::path dir = scratch("locked");
  fs::create_directories(dir);
  const int fd = ::open((dir / "run.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const std::string holder = "pid 12345 on testhost\n";
  ASSERT_EQ(::write(fd, holder.data(), holder.size()), static_cast<ssize_t>(holder.size()));
  const Result r = granrheo(kSmallDem + "--out " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.stderr_text.find("in use by another granrheo run (pid 12345 on testhost)"),
            std::string::npos)
      << r.stderr_text;
  EXPECT_EQ(std::count(r.stderr_text.begin(), r.stderr_text.end(), '\n'), 1) << r.stderr_text;
  EXPECT_FALSE(fs::exists(dir / "config.toml"));
  const Result resume = granrheo("run --quiet --resume " + dir.string());
  EXPECT_EQ(resume.exit_code, 2) << resume.stderr_text;
  ::close(fd);
  // Released: the run goes ahead.
  const Result free_run = granrheo(
      kSmallDem + "--set shear.cycles=0.01 --set shear.transient_cycles=0 --out " + dir.string());
  EXPECT_EQ(free_run.exit_code, 0) << free_run.stderr_text;
}

// A system that no machine here can hold is refused before anything is allocated or written.
TEST(RunLimits, TooLargeForMemoryIsRefused) {
  const fs::path dir = scratch("memory");
  const Result r = granrheo("run --quiet --set system.n=4000000000 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.stderr_text.rfind("granrheo: error: system.n: 4000000000 grains need about", 0), 0u)
      << r.stderr_text;
  EXPECT_FALSE(fs::exists(dir));
}

struct BadCase {
  const char* name;
  const char* settings;
  const char* expected;  // the start of the message after "granrheo: error: "
};

// Bad input per protocol: one line naming the key, exit 2, nothing written.
TEST(BadProtocolInput, OneLineNamingTheKey) {
  const std::vector<BadCase> cases = {
      {"steady_rate", "--set shear.protocol=steady --set shear.rate=-1", "shear.rate: expected"},
      {"steady_transient",
       "--set shear.protocol=steady --set shear.strain=1 --set shear.transient_strain=2",
       "shear.transient_strain: expected"},
      {"ramp", "--set shear.protocol=relaxation --set shear.ramp_time=0",
       "shear.ramp_time: expected"},
      {"duration", "--set shear.protocol=relaxation --set shear.duration=0",
       "shear.duration: expected"},
      {"points", "--set shear.protocol=amplitude-sweep --set shear.points=0",
       "shear.points: expected"},
      {"range",
       "--set shear.protocol=amplitude-sweep --set shear.gamma0_min=1 --set shear.gamma0_max=0.1",
       "shear.gamma0_max: expected"},
      {"whole_cycles", "--set shear.protocol=frequency-sweep --set shear.cycles=1.5",
       "shear.cycles: expected a whole number"},
      {"omega_min", "--set shear.protocol=frequency-sweep --set shear.omega_min=0",
       "shear.omega_min: expected"},
      {"unknown", "--set shear.protocol=creep", "shear.protocol: expected one of"},
      {"ramp_not_whole_steps", "--set shear.protocol=relaxation --set shear.ramp_time=0.5",
       "shear.ramp_time: expected a whole number of steps"},
      {"overflowing_range",
       "--set shear.protocol=amplitude-sweep --set shear.gamma0_min=1e-300 "
       "--set shear.gamma0_max=1e300 --set shear.points=3",
       "shear.gamma0_max: expected a range whose log-spaced points are finite"},
      {"no_step",
       "--set shear.protocol=steady --set shear.rate=1 --set shear.strain=1e-12 "
       "--set shear.transient_strain=0",
       "shear.strain: expected a protocol of at least one step"},
      {"aliased", "--set shear.omega=100", "shear.omega: expected omega dt <= pi"},
      {"no_measured_cycle",
       "--set shear.protocol=amplitude-sweep --set shear.cycles=1 --set shear.transient_cycles=0.5",
       "shear.transient_cycles: expected transient_cycles <= shear.cycles - 1"},
  };
  for (const BadCase& c : cases) {
    for (const std::string command : {"run --quiet ", "model --quiet --model kelvin-voigt "}) {
      const fs::path dir = scratch(c.name);
      const Result r = granrheo(command + c.settings + " --out " + dir.string());
      EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.stderr_text;
      EXPECT_NE(r.stderr_text.find("granrheo: error: "), std::string::npos) << c.name;
      EXPECT_NE(r.stderr_text.find(c.expected), std::string::npos)
          << c.name << ": " << r.stderr_text;
      EXPECT_EQ(std::count(r.stderr_text.begin(), r.stderr_text.end(), '\n'), 1)
          << c.name << ": " << r.stderr_text;
      EXPECT_FALSE(fs::exists(dir)) << c.name;
    }
  }
}

// Model parameters are bad input too: a negative modulus or viscosity is refused.
TEST(BadProtocolInput, NegativeModelParametersAreRefused) {
  for (const char* setting : {"--set model.G=-1", "--set model.eta=-0.5"}) {
    const fs::path dir = scratch("model");
    const Result r = granrheo(std::string("model --quiet --model kelvin-voigt ") + setting +
                              " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 2) << setting << ": " << r.stderr_text;
    EXPECT_NE(r.stderr_text.find("expected a value >= 0"), std::string::npos) << r.stderr_text;
    EXPECT_FALSE(fs::exists(dir)) << setting;
  }
}

}  // namespace
