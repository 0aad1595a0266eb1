// Herschel-Bulkley fit of a flow curve.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "../../support/random.hpp"
#include "analysis/flow_curve.hpp"

namespace granrheo::analysis {
namespace {

constexpr double kSc = 0.01, kA = 0.3, kN = 0.4;

double herschel_bulkley(double rate) { return kSc + kA * std::pow(rate, kN); }

// m log-spaced rates from 1e-5 to 1e-1.
std::vector<double> log_rates(int m) {
  std::vector<double> rates;
  for (int i = 0; i < m; ++i) rates.push_back(std::pow(10.0, -5.0 + 4.0 * i / (m - 1)));
  return rates;
}

std::vector<double> exact_stresses(const std::vector<double>& rates) {
  std::vector<double> s;
  for (const double r : rates) s.push_back(herschel_bulkley(r));
  return s;
}

using granrheo::testing::Normal;

TEST(FlowCurve, ExactDataRecoversFreeExponent) {
  const std::vector<double> rates = log_rates(8);
  const HerschelBulkleyFit f = fit_herschel_bulkley(rates, exact_stresses(rates));
  EXPECT_TRUE(f.determined) << f.reason;
  EXPECT_TRUE(f.unit_weights);
  EXPECT_FALSE(f.exponent_fixed);
  EXPECT_EQ(f.points, 8u);
  EXPECT_EQ(f.dof, 5u);
  // Exact data: only the golden-section width (1e-12 in log n) and rounding separate the fit
  // from the truth.
  EXPECT_NEAR(f.n, kN, 1e-6 * kN);
  EXPECT_NEAR(f.A, kA, 1e-6 * kA);
  EXPECT_NEAR(f.S_c, kSc, 1e-6 * kSc);
  EXPECT_LT(f.chi2, 1e-20);
}

TEST(FlowCurve, FixedExponentIsExactLinearFit) {
  const std::vector<double> rates = log_rates(8);
  HerschelBulkleyOptions options;
  options.fixed_exponent = kN;
  const HerschelBulkleyFit f = fit_herschel_bulkley(rates, exact_stresses(rates), {}, options);
  EXPECT_TRUE(f.determined) << f.reason;
  EXPECT_TRUE(f.exponent_fixed);
  EXPECT_EQ(f.n, kN);
  EXPECT_EQ(f.n_error, 0.0);
  EXPECT_EQ(f.dof, 6u);
  EXPECT_EQ(f.covariance.rows(), 2);
  // One QR solve of a well-scaled 8 x 2 system: rounding only.
  EXPECT_NEAR(f.S_c, kSc, 1e-10 * kSc);
  EXPECT_NEAR(f.A, kA, 1e-10 * kA);
}

TEST(FlowCurve, NoisyDataWithinErrors) {
  const std::vector<double> rates = log_rates(32);
  std::vector<double> stresses, errors;
  Normal z(42);
  for (const double r : rates) {
    const double s = herschel_bulkley(r);
    errors.push_back(0.02 * s);
    stresses.push_back(s + errors.back() * z());
  }
  const HerschelBulkleyFit f = fit_herschel_bulkley(rates, stresses, errors);
  EXPECT_TRUE(f.determined) << f.reason;
  EXPECT_FALSE(f.unit_weights);
  EXPECT_EQ(f.dof, 29u);
  // Estimates within 3 of their standard errors (a 0.3% two-sided chance each if the errors are
  // right).
  EXPECT_NEAR(f.n, kN, 3.0 * f.n_error);
  EXPECT_NEAR(f.A, kA, 3.0 * f.A_error);
  EXPECT_NEAR(f.S_c, kSc, 3.0 * f.S_c_error);
  // With the true errors chi^2 follows chi^2(dof): the reduced chi^2 has mean 1 and standard
  // deviation sqrt(2 / dof) = 0.26; 3 of those.
  EXPECT_NEAR(f.reduced_chi2, 1.0, 3.0 * std::sqrt(2.0 / 29.0));
}

TEST(FlowCurve, UnitWeightsScaleCovarianceByReducedChi2) {
  // The same constant error on every point: the weights are a common factor, so the fit is the
  // one without errors, and Cov(unit) = (chi2 / dof)_unit (J^T J)^-1 = reduced_chi2 Cov(errors).
  const std::vector<double> rates = log_rates(16);
  std::vector<double> stresses;
  Normal z(3);
  const double sigma = 0.002;
  for (const double r : rates) stresses.push_back(herschel_bulkley(r) + sigma * z());
  const std::vector<double> errors(rates.size(), sigma);
  const std::vector<double> zeros(rates.size(), 0.0);
  const HerschelBulkleyFit with = fit_herschel_bulkley(rates, stresses, errors);
  const HerschelBulkleyFit without = fit_herschel_bulkley(rates, stresses, zeros);
  ASSERT_TRUE(with.determined) << with.reason;
  ASSERT_TRUE(without.determined) << without.reason;
  EXPECT_FALSE(with.unit_weights);
  EXPECT_TRUE(without.unit_weights);  // all-zero errors mean none
  // chi^2(n) is flat at its minimum, so its rounding (relative 1e-16) moves the optimum by about
  // sqrt(1e-16 chi^2) n_error ~ 1e-7 n_error between the two (differently scaled) searches; 1e-5
  // standard errors is ample and still far below anything statistical.
  EXPECT_NEAR(without.n, with.n, 1e-5 * with.n_error);
  EXPECT_NEAR(without.S_c, with.S_c, 1e-5 * with.S_c_error);
  // The errors move with n through the Jacobian only (relative ~ |ln rate| dn ~ 1e-8).
  const double scale = std::sqrt(with.reduced_chi2);
  EXPECT_NEAR(without.n_error, with.n_error * scale, 1e-6 * with.n_error * scale);
  EXPECT_NEAR(without.A_error, with.A_error * scale, 1e-6 * with.A_error * scale);
  EXPECT_NEAR(without.chi2, with.chi2 * sigma * sigma, 1e-9 * without.chi2);
}

TEST(FlowCurve, TooFewPointsOrRates) {
  const std::vector<double> rates3 = {1e-4, 1e-3, 1e-2};
  const HerschelBulkleyFit three = fit_herschel_bulkley(rates3, exact_stresses(rates3));
  EXPECT_FALSE(three.determined);
  EXPECT_FALSE(three.reason.empty());
  EXPECT_TRUE(std::isnan(three.n));

  HerschelBulkleyOptions fixed;
  fixed.fixed_exponent = kN;
  const HerschelBulkleyFit three_fixed =
      fit_herschel_bulkley(rates3, exact_stresses(rates3), {}, fixed);
  EXPECT_TRUE(three_fixed.determined) << three_fixed.reason;  // 3 points suffice for 2 parameters

  const std::vector<double> one_rate(6, 1e-3);
  const std::vector<double> stresses = {0.1, 0.11, 0.09, 0.1, 0.105, 0.095};
  const HerschelBulkleyFit same = fit_herschel_bulkley(one_rate, stresses);
  EXPECT_FALSE(same.determined);
  EXPECT_EQ(same.distinct_rates, 1u);
  EXPECT_FALSE(same.reason.empty());
  EXPECT_FALSE(fit_herschel_bulkley(one_rate, stresses, {}, fixed).determined);

  const std::vector<double> two_rates = {1e-4, 1e-4, 1e-2, 1e-2};
  const HerschelBulkleyFit two =
      fit_herschel_bulkley(two_rates, exact_stresses(two_rates), {}, fixed);
  EXPECT_FALSE(two.determined);
  EXPECT_EQ(two.distinct_rates, 2u);
}

TEST(FlowCurve, ExponentBeyondBracketIsUndetermined) {
  // S = 0.01 + 0.3 gamma_dot^4 has its chi^2(n) minimum beyond the bracket's end at n = 3.
  const std::vector<double> rates = {0.2, 0.4, 0.6, 0.8, 1.0, 1.2};
  std::vector<double> stresses;
  for (const double r : rates) stresses.push_back(0.01 + 0.3 * std::pow(r, 4.0));
  const HerschelBulkleyFit f = fit_herschel_bulkley(rates, stresses);
  EXPECT_FALSE(f.determined);
  EXPECT_NEAR(f.n, 3.0, 1e-9);
  EXPECT_FALSE(f.reason.empty());
}

TEST(FlowCurve, FallingStressIsUndetermined) {
  const std::vector<double> rates = log_rates(8);
  std::vector<double> stresses;
  for (const double r : rates) stresses.push_back(0.5 - 0.3 * std::pow(r, kN));
  HerschelBulkleyOptions fixed;
  fixed.fixed_exponent = kN;
  const HerschelBulkleyFit f = fit_herschel_bulkley(rates, stresses, {}, fixed);
  EXPECT_FALSE(f.determined);
  EXPECT_NEAR(f.A, -0.3, 1e-10);  // the values found are still reported
  EXPECT_FALSE(f.reason.empty());
}

TEST(FlowCurve, BadInputsThrow) {
  const std::vector<double> s = {0.1, 0.2, 0.3, 0.4};
  const std::vector<double> good = {1e-4, 1e-3, 1e-2, 1e-1};
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double bad_rate : {0.0, -1e-3, inf, nan}) {
    std::vector<double> rates = good;
    rates[1] = bad_rate;
    EXPECT_THROW(fit_herschel_bulkley(rates, s), std::invalid_argument) << bad_rate;
  }
  const std::vector<double> bad_stress = {0.1, nan, 0.3, 0.4};
  EXPECT_THROW(fit_herschel_bulkley(good, bad_stress), std::invalid_argument);
  const std::vector<double> negative = {0.01, -0.01, 0.01, 0.01};
  EXPECT_THROW(fit_herschel_bulkley(good, s, negative), std::invalid_argument);
  const std::vector<double> some_zero = {0.01, 0.0, 0.01, 0.01};
  EXPECT_THROW(fit_herschel_bulkley(good, s, some_zero), std::invalid_argument);
  const std::vector<double> short_s = {0.1, 0.2};
  EXPECT_THROW(fit_herschel_bulkley(good, short_s), std::invalid_argument);
  HerschelBulkleyOptions zero_n;
  zero_n.fixed_exponent = 0.0;
  EXPECT_THROW(fit_herschel_bulkley(good, s, {}, zero_n), std::invalid_argument);
  HerschelBulkleyOptions bracket;
  bracket.exponent_min = 2.0;
  bracket.exponent_max = 1.0;
  EXPECT_THROW(fit_herschel_bulkley(good, s, {}, bracket), std::invalid_argument);
}

}  // namespace
}  // namespace granrheo::analysis
