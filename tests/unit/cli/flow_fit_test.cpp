// `granrheo fit --model herschel-bulkley` as a user runs it: the flow curve S = S_c + A rate^n
// over steady runs, one point per run from summary.json's analysis.flow. Model runs make the
// points cheaply and exactly: a Kelvin-Voigt solid with G = 0 flows at S = eta rate, and an
// elastic Bingham solid, once yielded, at S = G gamma_c + eta rate; both have S_stderr = 0, so
// the fit runs with unit weights.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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
  return granrheo::testing::scratch("granrheo_flow_test", name);
}

Result granrheo(const std::string& arguments) {
  return granrheo::testing::run_binary(GRANRHEO_BINARY, "granrheo_flow_test", arguments);
}

// Steady model runs of `model` (with its --set overrides) at `rates`, 2 strain units each after
// half a unit of transient: a few thousand rows at most.
std::vector<fs::path> steady_runs(const std::string& model, const std::vector<std::string>& rates) {
  std::vector<fs::path> dirs;
  for (const std::string& rate : rates) {
    const fs::path dir = scratch(model.substr(0, model.find(' ')) + "_rate_" + rate);
    const Result r = granrheo("model --quiet --model " + model +
                              " --set shear.protocol=steady --set shear.strain=2 "
                              "--set shear.transient_strain=0.5 --set shear.rate=" +
                              rate + " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    dirs.push_back(dir);
  }
  return dirs;
}

std::string joined(const std::vector<fs::path>& dirs) {
  std::string text;
  for (const fs::path& dir : dirs) {
    text += ' ';
    text += dir.string();
  }
  return text;
}

const std::vector<std::string> kFourRates = {"1e-3", "1e-2", "1e-1", "1"};

nlohmann::json parameter(const nlohmann::json& fit, const std::string& name) {
  for (const auto& p : fit["parameters"]) {
    if (p["name"] == name) return p;
  }
  ADD_FAILURE() << "no parameter " << name;
  return nullptr;
}

double value(const nlohmann::json& fit, const std::string& name) {
  return parameter(fit, name)["value"].get<double>();
}

TEST(CliFlowFit, KelvinVoigtFlowsLinearly) {
  const std::vector<fs::path> runs =
      steady_runs("kelvin-voigt --set model.G=0 --set model.eta=0.08", kFourRates);
  const fs::path out = scratch("fit") / "hb.json";
  const Result r =
      granrheo("fit --model herschel-bulkley" + joined(runs) + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  for (const char* text : {"S_c", "reduced chi^2", "points", "unit weights"}) {
    EXPECT_NE(r.stdout_text.find(text), std::string::npos) << r.stdout_text;
  }
  EXPECT_EQ(r.stdout_text.find("not determined"), std::string::npos) << r.stdout_text;
  const auto fit = nlohmann::json::parse(read_file(out));
  EXPECT_EQ(fit["model"], "herschel-bulkley");
  EXPECT_TRUE(fit["determined"].get<bool>()) << fit["reason"];
  EXPECT_TRUE(fit["unit_weights"].get<bool>());
  EXPECT_EQ(fit["points"].get<int>(), 4);
  EXPECT_EQ(fit["runs"].size(), 4u);
  EXPECT_NEAR(value(fit, "S_c"), 0.0, 1e-6 * 0.08);
  EXPECT_NEAR(value(fit, "A"), 0.08, 0.08e-6);
  EXPECT_NEAR(value(fit, "n"), 1.0, 1e-6);
  EXPECT_FALSE(parameter(fit, "n")["fixed"].get<bool>());
  EXPECT_TRUE(parameter(fit, "n").contains("error"));

  // --exponent fixes n: the paper's 2/5, reported as fixed, without an error of its own.
  const fs::path fixed = scratch("fit_fixed") / "hb.json";
  const Result f = granrheo("fit --model herschel-bulkley --exponent 0.4" + joined(runs) +
                            " --out " + fixed.string());
  ASSERT_EQ(f.exit_code, 0) << f.stderr_text;
  EXPECT_NE(f.stdout_text.find("(fixed)"), std::string::npos) << f.stdout_text;
  const auto at_fixed = nlohmann::json::parse(read_file(fixed));
  EXPECT_EQ(value(at_fixed, "n"), 0.4);
  EXPECT_TRUE(parameter(at_fixed, "n")["fixed"].get<bool>());
  EXPECT_FALSE(parameter(at_fixed, "n").contains("error"));
  EXPECT_EQ(at_fixed["dof"].get<int>(), 2);  // 4 points, S_c and A
}

TEST(CliFlowFit, BinghamYieldStressIsGTimesGammaC) {
  const std::vector<fs::path> runs = steady_runs(
      "bingham --set model.G=0.03 --set model.gamma_c=0.05 --set model.eta=0.1", kFourRates);
  const Result r = granrheo("fit --quiet --model herschel-bulkley" + joined(runs));
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(r.stdout_text, "");
  EXPECT_EQ(r.stderr_text, "");
  // The default file goes into the first run directory, as for the other models.
  const auto fit = nlohmann::json::parse(read_file(runs.front() / "fit-herschel-bulkley.json"));
  EXPECT_TRUE(fit["determined"].get<bool>()) << fit["reason"];
  EXPECT_NEAR(value(fit, "S_c"), 0.03 * 0.05, 0.03 * 0.05 * 1e-6);
  EXPECT_NEAR(value(fit, "A"), 0.1, 0.1e-6);
  EXPECT_NEAR(value(fit, "n"), 1.0, 1e-6);
}

// Three points cannot determine three parameters: the fit is a result that says so, exit 0.
TEST(CliFlowFit, UndeterminedFitIsReportedNotFailed) {
  const std::vector<fs::path> runs =
      steady_runs("bingham", std::vector<std::string>(kFourRates.begin(), kFourRates.end() - 1));
  const fs::path out = scratch("fit") / "hb.json";
  const Result r =
      granrheo("fit --model herschel-bulkley" + joined(runs) + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(r.stdout_text.find("not determined: fewer than 4 points"), std::string::npos)
      << r.stdout_text;
  EXPECT_NE(r.stderr_text.find("warning"), std::string::npos) << r.stderr_text;
  const auto fit = nlohmann::json::parse(read_file(out));
  EXPECT_FALSE(fit["determined"].get<bool>());
  EXPECT_NE(fit["reason"].get<std::string>().find("fewer than 4 points"), std::string::npos);
  EXPECT_TRUE(parameter(fit, "S_c")["value"].is_null());

  // With n fixed, three points leave one degree of freedom: determined.
  const Result fixed = granrheo("fit --model herschel-bulkley --exponent 0.4" + joined(runs) +
                                " --out " + out.string());
  ASSERT_EQ(fixed.exit_code, 0) << fixed.stderr_text;
  EXPECT_TRUE(nlohmann::json::parse(read_file(out))["determined"].get<bool>());
}

// --exponent keeps its meaning for otsuki-hayakawa: the fixed p, default 2/5.
TEST(CliFlowFit, ExponentStillFixesOtsukiHayakawaP) {
  const fs::path dir = scratch("oh");
  ASSERT_EQ(granrheo("model --quiet --model otsuki-hayakawa --set model.p=0.5 "
                     "--set shear.omega=0.1 --out " +
                     dir.string())
                .exit_code,
            0);
  const fs::path out = scratch("fit") / "oh.json";
  const Result r = granrheo("fit --quiet --model otsuki-hayakawa --exponent 0.5 " + dir.string() +
                            " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const auto fit = nlohmann::json::parse(read_file(out));
  EXPECT_EQ(value(fit, "p"), 0.5);
  EXPECT_NEAR(value(fit, "eta_prime"), 0.06, 0.06e-6);
}

TEST(CliFlowFit, BadInputOneLineExitTwoNothingWritten) {
  const std::vector<fs::path> runs = steady_runs("bingham", kFourRates);
  const fs::path oscillatory = scratch("oscillatory");
  ASSERT_EQ(
      granrheo("model --quiet --model bingham --set shear.omega=0.1 --out " + oscillatory.string())
          .exit_code,
      0);
  const fs::path no_summary = scratch("no_summary");
  fs::create_directories(no_summary);
  const fs::path broken = scratch("broken");
  fs::create_directories(broken);
  std::ofstream(broken / "summary.json") << "{\"analysis\": ";
  const fs::path no_flow = scratch("no_flow");
  fs::create_directories(no_flow);
  std::ofstream(no_flow / "summary.json") << "{\"protocol\": \"steady\", \"analysis\": {}}";

  const std::string fit = "fit --model herschel-bulkley" + joined(runs);
  const struct {
    std::string arguments, expected;
  } cases[] = {
      {fit + " " + oscillatory.string(),
       oscillatory.string() + ": shear.protocol is 'oscillatory', not 'steady'"},
      {fit + " " + no_summary.string(), no_summary.string() + ": no summary.json"},
      {fit + " " + broken.string(), (broken / "summary.json").string() + ": "},
      {fit + " " + no_flow.string(), no_flow.string() + ": summary.json has no analysis.flow"},
      {fit + " /nonexistent/run", "/nonexistent/run: no such directory"},
      {fit + " --offset", "--offset: herschel-bulkley always fits its yield stress"},
      {fit + " --exponent 0", "--exponent: expected a finite number > 0"},
      {"fit --model nope" + joined(runs), "unknown model 'nope' (known: "},
  };
  const fs::path out = scratch("out") / "hb.json";
  for (const auto& [arguments, expected] : cases) {
    const Result r = granrheo(arguments + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << arguments << ": " << r.stderr_text;
    EXPECT_EQ(r.stderr_text.rfind("granrheo: error: ", 0), 0u) << r.stderr_text;
    EXPECT_NE(r.stderr_text.find(expected), std::string::npos) << r.stderr_text;
    EXPECT_EQ(std::count(r.stderr_text.begin(), r.stderr_text.end(), '\n'), 1) << r.stderr_text;
    EXPECT_FALSE(fs::exists(out)) << arguments;
  }
  // The unknown-model message lists the flow-curve fit with the models.
  EXPECT_NE(granrheo("fit --model nope" + joined(runs)).stderr_text.find("herschel-bulkley"),
            std::string::npos);
}

}  // namespace
