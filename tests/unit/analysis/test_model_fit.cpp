// Fitting the models back to data they generated.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/model_fit.hpp"

namespace granrheo::analysis {
namespace {

// Four frequencies as in the paper's Fig. 3 (gamma0 = 1), 200 samples per cycle, 2 cycles.
std::vector<Series> generate(const Model& m, double gamma0 = 1.0) {
  std::vector<Series> runs;
  for (double omega : {1e-1, 1e-2, 1e-3, 1e-4}) {
    const Protocol p = Protocol::oscillatory(gamma0, omega);
    runs.push_back(simulate(m, p, p.period() / 200.0, 401));
  }
  return runs;
}

double param(const ModelFit& f, std::string_view name) {
  for (const FittedParameter& p : f.parameters) {
    if (p.name == name) return p.value;
  }
  ADD_FAILURE() << "no parameter " << name;
  return 0.0;
}

// Linear in (G, eta): exact data come back to rounding (checked at 1e-9 relative).
TEST(ModelFit, KelvinVoigtRecovers) {
  Model truth = make_model("kelvin-voigt");
  truth.set("G", 0.5);
  truth.set("eta", 2.0);
  const ModelFit f = fit_model("kelvin-voigt", generate(truth, 1e-4));
  EXPECT_NEAR(param(f, "G"), 0.5, 1e-9 * 0.5);
  EXPECT_NEAR(param(f, "eta"), 2.0, 1e-9 * 2.0);
  EXPECT_NEAR(f.r2, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(f.model.get("G"), param(f, "G"));
}

// Exact elastic Bingham data: the profile RSS vanishes at the true gamma_c and grows
// quadratically about it, so the golden search resolves gamma_c down to its bracket tolerance
// (1e-10 in log gamma_c; observed error ~7e-12). Tolerance 1e-9 relative on all parameters.
TEST(ModelFit, ElasticBinghamRecovers) {
  Model truth = make_model("bingham");
  truth.set("G", 0.03);
  truth.set("eta", 0.5);
  truth.set("gamma_c", 0.08);
  const ModelFit f = fit_model("bingham", generate(truth));
  EXPECT_NEAR(param(f, "G"), 0.03, 1e-9 * 0.03);
  EXPECT_NEAR(param(f, "eta"), 0.5, 1e-9 * 0.5);
  EXPECT_NEAR(param(f, "gamma_c"), 0.08, 1e-9 * 0.08);
  EXPECT_LT(f.residual_rms, 1e-10);
}

// The paper's model with its own parameters (G, eta', gamma_c) = (0.02, 0.06, 0.06) and p = 2/5
// fixed. As for Bingham the zero-floor quadratic RSS lets the golden search reach its bracket
// tolerance (observed gamma_c error ~5e-12); tolerance 1e-9 relative.
TEST(ModelFit, OtsukiHayakawaRecovers) {
  const Model truth = make_model("otsuki-hayakawa");
  const ModelFit f = fit_model("otsuki-hayakawa", generate(truth));
  EXPECT_NEAR(param(f, "G"), 0.02, 1e-9 * 0.02);
  EXPECT_NEAR(param(f, "eta_prime"), 0.06, 1e-9 * 0.06);
  EXPECT_NEAR(param(f, "gamma_c"), 0.06, 1e-9 * 0.06);
  EXPECT_DOUBLE_EQ(param(f, "p"), 0.4);
  EXPECT_NEAR(f.model.get("gamma_c"), 0.06, 1e-9 * 0.06);
}

// With noise (sd 1e-4, fixed seed) the truth should lie within 4 standard errors, the errors
// being positive and finite; the offset S0 is recovered as well. A loose statistical check.
TEST(ModelFit, NoisyFitErrorsAreSensible) {
  const Model truth = make_model("otsuki-hayakawa");
  std::vector<Series> runs = generate(truth);
  std::mt19937 rng(12345);
  std::normal_distribution<double> noise(0.0, 1e-4);
  for (Series& s : runs) {
    for (double& S : s.S) S += 0.001 + noise(rng);
  }
  FitOptions opt;
  opt.offset = true;
  const ModelFit f = fit_model("otsuki-hayakawa", runs, opt);
  const double truth_values[] = {0.02, 0.06, 0.06};
  for (std::size_t i = 0; i < 3; ++i) {
    const FittedParameter& p = f.parameters[i];
    EXPECT_TRUE(std::isfinite(p.error) && p.error > 0.0) << p.name;
    EXPECT_NEAR(p.value, truth_values[i], 4.0 * p.error) << p.name;
  }
  EXPECT_EQ(f.parameters.back().name, "S0");
  EXPECT_NEAR(f.parameters.back().value, 0.001, 4.0 * f.parameters.back().error);
  EXPECT_NEAR(f.residual_rms, 1e-4, 0.1e-4);
}

// t_begin leaves the first cycle (transient) out of the residual while gamma_E still starts at
// t = 0: the fit is exact all the same.
TEST(ModelFit, WindowedFit) {
  const Model truth = make_model("bingham");
  const std::vector<Series> runs = generate(truth);
  FitOptions opt;
  opt.t_begin = 0.999 * runs[0].protocol.period();  // the first cycle of the fastest run
  const ModelFit f = fit_model("bingham", std::span<const Series>(runs.data(), 1), opt);
  EXPECT_EQ(f.n, 201u);
  EXPECT_NEAR(param(f, "gamma_c"), 0.06, 1e-9 * 0.06);
  EXPECT_THROW(fit_model("maxwell", runs), std::invalid_argument);
}

}  // namespace
}  // namespace granrheo::analysis
