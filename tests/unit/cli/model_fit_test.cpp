// `granrheo model`, `granrheo fit` and `granrheo plot` as a user runs them: the model's stress
// against the paper's equations worked out by hand, exact recovery of the parameters from the
// model's own (noise-free) output, and one-line exit-2 errors for bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "../../support/cli.hpp"
#include "../../support/files.hpp"
#include "io/timeseries.hpp"

namespace {

namespace fs = std::filesystem;

using granrheo::testing::read_file;
using Result = granrheo::testing::CliResult;

fs::path scratch(const std::string& name) {
  return granrheo::testing::scratch("granrheo_models_test", name);
}

Result granrheo(const std::string& arguments) {
  return granrheo::testing::run_binary(GRANRHEO_BINARY, "granrheo_models_test", arguments);
}

struct Row {
  double t, gamma, gamma_dot, S;
  bool transient;
};

// The columns of timeseries.csv that the model defines, by header name.
std::vector<Row> read_rows(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, granrheo::io::timeseries_header());
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');) f.push_back(field);
    EXPECT_EQ(f.size(), granrheo::io::kTimeseriesColumns.size()) << line;
    if (f.size() != granrheo::io::kTimeseriesColumns.size()) break;
    // step,t,cycle,transient,gamma,gamma_dot,S,...
    rows.push_back(
        {std::stod(f[1]), std::stod(f[4]), std::stod(f[5]), std::stod(f[6]), f[3] == "1"});
    EXPECT_EQ(f[7], "nan") << "S_el: a model has no contact stresses";
  }
  return rows;
}

double signed_power(double x, double p) {
  return x > 0 ? std::pow(x, p) : (x < 0 ? -std::pow(-x, p) : 0.0);
}

bool matplotlib_available() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0;
}

// gamma0 = 1, omega = 0.1, 2 cycles: T = 20 pi = 62.8, ceil(2 T / 0.2) = 629 steps, and
// auto_output_every gives one row per step (T / 0.2 / 1000 rounds to 0, clamped to 1).
const std::string kPaperModel =
    "model --quiet --model otsuki-hayakawa --set shear.omega=0.1 --set shear.cycles=2";

TEST(CliModel, OtsukiHayakawaMatchesThePapersEquation) {
  const fs::path dir = scratch("oh");
  const Result r = granrheo(kPaperModel + " --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const std::vector<Row> rows = read_rows(dir / "timeseries.csv");
  ASSERT_EQ(rows.size(), 629u);

  // Paper eq. (16) with G = 0.02, eta' = 0.06, gamma_c = 0.06, p = 2/5. gamma_E by hand: from
  // rest it follows gamma up to gamma_c; after the top (gamma = 2) it follows the decrease
  // from +gamma_c down to -gamma_c; on the next rise from -gamma_c up to +gamma_c (gamma = 2 gc).
  const double G = 0.02, eta = 0.06, gc = 0.06, T = 2.0 * std::numbers::pi / 0.1;
  int rising_yielded = 0, rising_elastic = 0, falling_yielded = 0;
  for (const Row& row : rows) {
    const double phase = std::fmod(row.t, T);
    const bool rising = phase < T / 2;
    const bool first_rise = row.t < T / 2;
    double ge = 0.0;
    if (first_rise) {
      ge = std::min(row.gamma, gc);
    } else if (rising) {
      ge = std::min(-gc + row.gamma, gc);
      (ge < gc ? rising_elastic : rising_yielded) += 1;
    } else {
      ge = std::max(gc - (2.0 - row.gamma), -gc);
      falling_yielded += ge == -gc ? 1 : 0;
    }
    const double expected = G * ge + eta * signed_power(row.gamma_dot, 0.4);
    EXPECT_NEAR(row.S, expected, 1e-12) << "t = " << row.t;
    EXPECT_EQ(row.transient, row.t < T) << "t = " << row.t;
  }
  EXPECT_GT(rising_yielded, 50);
  EXPECT_GT(rising_elastic, 5);
  EXPECT_GT(falling_yielded, 50);

  // Two rows by name: a quarter into the second cycle (rising, yielded) and three quarters in
  // (falling, yielded): S = +-(G gamma_c + eta' |gamma_dot|^0.4).
  for (const double at : {1.25 * T, 1.75 * T}) {
    const auto row = std::min_element(rows.begin(), rows.end(), [&](const Row& a, const Row& b) {
      return std::abs(a.t - at) < std::abs(b.t - at);
    });
    const double sign = row->gamma_dot > 0 ? 1.0 : -1.0;
    EXPECT_NEAR(row->S, sign * (G * gc + eta * std::pow(std::abs(row->gamma_dot), 0.4)), 1e-12);
  }

  const auto summary = nlohmann::json::parse(read_file(dir / "summary.json"));
  EXPECT_EQ(summary["model"], "otsuki-hayakawa");
  EXPECT_EQ(summary["parameters"]["G"].get<double>(), 0.02);
  EXPECT_EQ(summary["parameters"]["eta_prime"].get<double>(), 0.06);
  EXPECT_EQ(summary["parameters"]["gamma_c"].get<double>(), 0.06);
  double s_max = -1.0;
  for (const Row& row : rows) {
    if (row.t >= T) s_max = std::max(s_max, row.S);
  }
  EXPECT_EQ(summary["S_max_last_cycle"].get<double>(), s_max);
  EXPECT_LT(summary["S_min_last_cycle"].get<double>(), 0.0);
  const std::string config = read_file(dir / "config.toml");
  EXPECT_NE(config.find("[model]\nname = \"otsuki-hayakawa\"\n"), std::string::npos) << config;

  // The resolved config.toml, [model] table included, reproduces the run bit for bit.
  const fs::path again = scratch("oh_again");
  ASSERT_EQ(granrheo("model --quiet " + (dir / "config.toml").string() + " --out " + again.string())
                .exit_code,
            0);
  EXPECT_EQ(read_file(again / "timeseries.csv"), read_file(dir / "timeseries.csv"));
}

nlohmann::json parameters(const fs::path& fit_json) {
  return nlohmann::json::parse(read_file(fit_json))["parameters"];
}

// The entry of the "parameters" list called `name` (null if none).
nlohmann::json entry(const nlohmann::json& parameters, const std::string& name) {
  for (const auto& p : parameters) {
    if (p["name"] == name) return p;
  }
  ADD_FAILURE() << "no parameter " << name;
  return nullptr;
}

double value(const nlohmann::json& parameters, const char* name) {
  return entry(parameters, name)["value"].get<double>();
}

TEST(CliFit, RecoversTheModelsOwnParameters) {
  const fs::path dir = scratch("fit_oh");
  ASSERT_EQ(granrheo(kPaperModel + " --out " + dir.string()).exit_code, 0);
  const Result r = granrheo("fit " + dir.string() + " --model otsuki-hayakawa");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  for (const char* text : {"eta_prime", "gamma_c", "residual RMS", "R^2"}) {
    EXPECT_NE(r.stdout_text.find(text), std::string::npos) << r.stdout_text;
  }
  const nlohmann::json p = parameters(dir / "fit-otsuki-hayakawa.json");
  EXPECT_NEAR(value(p, "G"), 0.02, 0.02e-6);
  EXPECT_NEAR(value(p, "eta_prime"), 0.06, 0.06e-6);
  EXPECT_NEAR(value(p, "gamma_c"), 0.06, 0.06e-6);
  EXPECT_EQ(value(p, "p"), 0.4);
  EXPECT_TRUE(entry(p, "p")["fixed"].get<bool>());
  EXPECT_FALSE(entry(p, "G")["fixed"].get<bool>());
  EXPECT_LT(entry(p, "gamma_c")["error"].get<double>(), 1e-9);
  const auto fit = nlohmann::json::parse(read_file(dir / "fit-otsuki-hayakawa.json"));
  EXPECT_EQ(fit["samples"].get<int>(), 629 - 315);  // rows with t < T = 62.83 dropped
  EXPECT_GT(fit["r2"].get<double>(), 1.0 - 1e-12);
}

TEST(CliFit, JointFitOverTwoFrequencies) {
  const std::string model =
      "model --quiet --model otsuki-hayakawa --set model.G=0.03 --set model.eta_prime=0.05 "
      "--set model.gamma_c=0.08 --set shear.cycles=2";
  const fs::path fast = scratch("joint_fast");
  const fs::path slow = scratch("joint_slow");
  ASSERT_EQ(granrheo(model + " --set shear.omega=0.1 --out " + fast.string()).exit_code, 0);
  ASSERT_EQ(granrheo(model + " --set shear.omega=0.05 --out " + slow.string()).exit_code, 0);
  const fs::path out = scratch("joint_fit") / "fit.json";
  const Result r = granrheo("fit --quiet " + fast.string() + " " + slow.string() +
                            " --model otsuki-hayakawa --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(r.stdout_text, "");
  const nlohmann::json p = parameters(out);
  EXPECT_NEAR(value(p, "G"), 0.03, 0.03e-6);
  EXPECT_NEAR(value(p, "eta_prime"), 0.05, 0.05e-6);
  EXPECT_NEAR(value(p, "gamma_c"), 0.08, 0.08e-6);
  EXPECT_EQ(nlohmann::json::parse(read_file(out))["runs"].size(), 2u);
}

TEST(CliFit, KelvinVoigt) {
  const fs::path dir = scratch("fit_kv");
  ASSERT_EQ(granrheo("model --quiet --model kelvin-voigt --set model.G=0.025 --set model.eta=0.1 "
                     "--set shear.gamma0=1e-4 --set shear.omega=0.1 --out " +
                     dir.string())
                .exit_code,
            0);
  const fs::path out = dir / "kv.json";
  ASSERT_EQ(granrheo("fit --quiet " + dir.string() + " --model kelvin-voigt --out " + out.string())
                .exit_code,
            0);
  const nlohmann::json p = parameters(out);
  EXPECT_NEAR(value(p, "G"), 0.025, 0.025e-9);
  EXPECT_NEAR(value(p, "eta"), 0.1, 0.1e-9);
}

struct BadInput {
  std::string arguments;
  std::string expected_in_message;
};

class CliModelBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(CliModelBadInput, OneLineExitTwoNothingCreated) {
  const fs::path dir = scratch("bad");
  const Result result = granrheo(GetParam().arguments + " --out " + dir.string());
  EXPECT_EQ(result.exit_code, 2) << result.stderr_text;
  EXPECT_EQ(result.stderr_text.rfind("granrheo: error: ", 0), 0u) << result.stderr_text;
  EXPECT_NE(result.stderr_text.find(GetParam().expected_in_message), std::string::npos)
      << result.stderr_text;
  EXPECT_EQ(std::count(result.stderr_text.begin(), result.stderr_text.end(), '\n'), 1)
      << result.stderr_text;
  EXPECT_FALSE(fs::exists(dir));
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, CliModelBadInput,
    ::testing::Values(
        BadInput{"model --model nope", "unknown model 'nope'"},
        BadInput{"model", "--model is required"},
        // The message lists the valid names.
        BadInput{"model --model otsuki-hayakawa --set model.eta=1",
                 "no parameter 'eta' (valid: G, eta_prime, gamma_c, p)"},
        BadInput{"model --model bingham --set model.gamma_c=-1", "gamma_c must be > 0"},
        BadInput{"model --model bingham --set model.G=abc", "model.G"},
        BadInput{"model --model bingham --set shear.omega=0", "shear.omega"},
        BadInput{"model --model bingham /nonexistent/config.toml", "/nonexistent/config.toml"}));

// Fit and plot read the same run directories; bad ones are answered alike.
class CliReadBadInput : public ::testing::TestWithParam<std::string> {};

TEST_P(CliReadBadInput, OneLineExitTwo) {
  const fs::path good = scratch("read_good");
  ASSERT_EQ(granrheo("model --quiet --model bingham --set shear.omega=0.1 --out " + good.string())
                .exit_code,
            0);
  // The third line of timeseries.csv (the second data row) cut short.
  const fs::path broken = scratch("read_broken");
  fs::create_directories(broken);
  fs::copy_file(good / "config.toml", broken / "config.toml");
  {
    std::ifstream in(good / "timeseries.csv");
    std::ofstream out(broken / "timeseries.csv");
    std::string line;
    for (int i = 0; std::getline(in, line); ++i)
      out << (i == 2 ? line.substr(0, 10) : line) << "\n";
  }
  // A config.toml of another run: the strain does not match.
  const fs::path mismatched = scratch("read_mismatched");
  fs::create_directories(mismatched);
  fs::copy_file(good / "timeseries.csv", mismatched / "timeseries.csv");
  std::ofstream(mismatched / "config.toml") << "[shear]\nomega = 0.2\n";

  const std::string command = GetParam();
  const std::vector<std::pair<std::string, std::string>> cases{
      {command + " /nonexistent/run", "/nonexistent/run: no such directory"},
      {command + " " + broken.string(),
       "timeseries.csv:3: expected " + std::to_string(granrheo::io::kTimeseriesColumns.size()) +
           " fields"},
      {command + " " + mismatched.string(), "timeseries.csv:3: gamma = "},
  };
  for (const auto& [arguments, expected] : cases) {
    const Result result = granrheo(arguments);
    EXPECT_EQ(result.exit_code, 2) << arguments << ": " << result.stderr_text;
    EXPECT_NE(result.stderr_text.find(expected), std::string::npos) << result.stderr_text;
    EXPECT_EQ(std::count(result.stderr_text.begin(), result.stderr_text.end(), '\n'), 1)
        << result.stderr_text;
  }
  if (command.rfind("fit", 0) == 0) {
    const Result result = granrheo("fit " + good.string() + " --model nope");
    EXPECT_EQ(result.exit_code, 2);
    EXPECT_NE(result.stderr_text.find("unknown model 'nope'"), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(Commands, CliReadBadInput,
                         ::testing::Values("fit --model otsuki-hayakawa", "plot"));

TEST(CliPlot, WritesPngAndPdf) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const fs::path dir = scratch("plot_run");
  ASSERT_EQ(granrheo(kPaperModel + " --out " + dir.string()).exit_code, 0);
  const fs::path png = scratch("plot_figure") / "fig.png";
  const Result r = granrheo("plot " + dir.string() + " --title 'model run' --out " + png.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(r.stdout_text, png.string() + "\n");
  EXPECT_EQ(read_file(png).substr(0, 4), "\x89PNG");
  EXPECT_EQ(read_file(fs::path(png).replace_extension(".pdf")).substr(0, 4), "%PDF");
  // A single curve is labelled by its protocol's defining values, and the model's name.
  EXPECT_EQ(read_file(fs::path(png).replace_extension(".legend.txt")),
            "$\\omega = 10^{-1}$, $\\gamma_0 = 1$ (otsuki-hayakawa)\n");

  const Result bad = granrheo("plot " + dir.string() + " --out " + (dir / "fig.svg").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.stderr_text.find(".png"), std::string::npos);
}

// The figure a protocol calls for, drawn from cheap runs (model runs, and DEM runs of 300
// grains); the legend, as written to FILE.legend.txt, names what differs between the runs.
struct Figure {
  Result result;
  fs::path png;
  std::string legend;
};

Figure plot(const std::vector<fs::path>& dirs, const fs::path& png = {}) {
  std::string arguments = "plot";
  // Appended piece by piece: GCC 12's -Wrestrict misfires on `" " + std::string` here.
  for (const fs::path& dir : dirs) {
    arguments += ' ';
    arguments += dir.string();
  }
  if (!png.empty()) {
    arguments += " --out ";
    arguments += png.string();
  }
  Figure figure;
  figure.result = granrheo(arguments);
  figure.png = png;
  if (figure.result.exit_code == 0) {
    const std::string& out = figure.result.stdout_text;
    figure.png = out.substr(0, out.find('\n'));
    figure.legend = read_file(fs::path(figure.png).replace_extension(".legend.txt"));
    EXPECT_EQ(read_file(figure.png).substr(0, 4), "\x89PNG");
    EXPECT_EQ(read_file(fs::path(figure.png).replace_extension(".pdf")).substr(0, 4), "%PDF");
  }
  return figure;
}

fs::path model_run(const std::string& name, const std::string& arguments) {
  const fs::path dir = scratch(name);
  const Result r = granrheo("model --quiet " + arguments + " --out " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
  return dir;
}

fs::path dem_run(const std::string& name, const std::string& arguments) {
  const fs::path dir = scratch(name);
  const Result r =
      granrheo("run --quiet --set system.n=300 " + arguments + " --out " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
  return dir;
}

// Today's complaint: a 3D and a 2D run at the same omega and gamma0 were both labelled by omega
// and gamma0. What differs labels the curves; what they share titles the legend.
TEST(CliPlot, LegendNamesWhatDiffers) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const fs::path three = dem_run("3d", "--set shear.omega=0.1");
  const fs::path two =
      dem_run("2d", "--set shear.omega=0.1 --set system.dimension=2 --set system.phi=0.87");
  const Figure f = plot({three, two});
  ASSERT_EQ(f.result.exit_code, 0) << f.result.stderr_text;
  EXPECT_EQ(f.png, three / "lissajous.png");
  EXPECT_EQ(f.legend,
            "title: $\\omega = 10^{-1}$, $\\gamma_0 = 1$\n"
            "3D, $\\phi = 0.67$\n"
            "2D, $\\phi = 0.87$\n");
}

TEST(CliPlot, FlowCurveOfSteadyRuns) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  // Two flow curves of three rates each: the runs alike but for the rate are one curve.
  std::vector<fs::path> dirs;
  for (const char* eta : {"0.06", "0.2"}) {
    for (const char* rate : {"1e-3", "1e-2", "1e-1"}) {
      dirs.push_back(model_run(std::string("steady_") + eta + "_" + rate,
                               std::string("--model bingham --set shear.protocol=steady "
                                           "--set shear.strain=2 --set shear.transient_strain=0.5 "
                                           "--set model.eta=") +
                                   eta + " --set shear.rate=" + rate));
    }
  }
  const Figure f = plot(dirs);
  ASSERT_EQ(f.result.exit_code, 0) << f.result.stderr_text;
  EXPECT_EQ(f.png, dirs.front() / "flow_curve.png");
  EXPECT_EQ(f.legend, "$\\eta = 0.06$\n$\\eta = 0.2$\n");

  // A DEM flow curve of one packing: labelled by its dimension and phi.
  std::vector<fs::path> dem;
  for (const char* rate : {"1e-2", "3e-2"}) {
    dem.push_back(dem_run(std::string("steady_dem_") + rate,
                          std::string("--set shear.protocol=steady --set shear.strain=1 "
                                      "--set shear.transient_strain=0.5 --set shear.rate=") +
                              rate));
  }
  const Figure g = plot(dem, scratch("flow_figure") / "flow.png");
  ASSERT_EQ(g.result.exit_code, 0) << g.result.stderr_text;
  EXPECT_EQ(g.legend, "3D, $\\phi = 0.67$\n");
}

TEST(CliPlot, ModuliOfSweeps) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const std::string sweep =
      "--model otsuki-hayakawa --set shear.protocol=amplitude-sweep --set shear.points=3 "
      "--set shear.cycles=2";
  const fs::path fast = model_run("amplitude_fast", sweep + " --set shear.omega=0.1");
  const fs::path slow = model_run("amplitude_slow", sweep + " --set shear.omega=0.05");
  const Figure f = plot({fast, slow});
  ASSERT_EQ(f.result.exit_code, 0) << f.result.stderr_text;
  EXPECT_EQ(f.png, fast / "moduli.png");
  EXPECT_EQ(f.legend, "$\\omega = 10^{-1}$\n$\\omega = 0.05$\n$G'$\n$G''$\n");

  const fs::path frequency =
      model_run("frequency",
                "--model otsuki-hayakawa --set shear.protocol=frequency-sweep "
                "--set shear.points=3 --set shear.cycles=2 --set shear.gamma0=0.5 "
                "--set shear.omega_min=0.05");
  const Figure g = plot({frequency});
  ASSERT_EQ(g.result.exit_code, 0) << g.result.stderr_text;
  EXPECT_EQ(g.legend, "$\\gamma_0 = 0.5$ (otsuki-hayakawa)\n$G'$\n$G''$\n");
}

TEST(CliPlot, RelaxationModulus) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const std::string step =
      "--set shear.protocol=relaxation --set shear.gamma0=0.01 "
      "--set shear.duration=200";
  const fs::path dem = dem_run("relaxation_dem", step);
  const fs::path model = model_run("relaxation_model", "--model bingham " + step);
  const Figure f = plot({dem, model}, scratch("relaxation_figure") / "g.png");
  ASSERT_EQ(f.result.exit_code, 0) << f.result.stderr_text;
  EXPECT_EQ(f.legend, "title: $\\gamma_0 = 10^{-2}$\nDEM\nbingham\n");
}

TEST(CliPlot, MixedProtocolsAreRefused) {
  const fs::path steady = model_run("mixed_steady",
                                    "--model bingham --set shear.protocol=steady "
                                    "--set shear.strain=1 --set shear.transient_strain=0.5 "
                                    "--set shear.rate=0.1");
  const fs::path oscillatory = model_run("mixed_oscillatory",
                                         "--model bingham "
                                         "--set shear.omega=0.1");
  const fs::path png = scratch("mixed_figure") / "fig.png";
  const Figure f = plot({steady, oscillatory}, png);
  EXPECT_EQ(f.result.exit_code, 2) << f.result.stderr_text;
  EXPECT_NE(
      f.result.stderr_text.find(oscillatory.string() + ": shear.protocol is 'oscillatory' but " +
                                steady.string() + " is 'steady'"),
      std::string::npos)
      << f.result.stderr_text;
  EXPECT_EQ(std::count(f.result.stderr_text.begin(), f.result.stderr_text.end(), '\n'), 1);
  EXPECT_FALSE(fs::exists(png.parent_path()));
}

}  // namespace
