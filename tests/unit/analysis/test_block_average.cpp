// Blocking estimate of the standard error of a correlated mean (Flyvbjerg & Petersen 1989).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "../../support/random.hpp"
#include "analysis/block_average.hpp"

namespace granrheo::analysis {
namespace {

using granrheo::testing::Normal;

// AR(1) x_{i+1} = rho x_i + sqrt(1 - rho^2) eps_i started in its stationary law, so every x_i
// is N(0, 1) and the correlation at lag k is rho^k.
std::vector<double> ar1(std::size_t n, double rho, std::uint64_t seed) {
  Normal eps(seed);
  std::vector<double> x(n);
  x[0] = eps();
  const double c = std::sqrt(1.0 - rho * rho);
  for (std::size_t i = 1; i < n; ++i) x[i] = rho * x[i - 1] + c * eps();
  return x;
}

TEST(BlockAverage, IidNormalGivesSigmaOverRootN) {
  const std::size_t n = std::size_t{1} << 16;
  const double mu = 5.0, sigma = 2.0;
  Normal z(20240611);
  std::vector<double> x(n);
  for (double& v : x) v = mu + sigma * z();
  const BlockAverage b = block_average(x);
  const double expected = sigma / std::sqrt(static_cast<double>(n));
  EXPECT_EQ(b.samples, n);
  EXPECT_TRUE(b.plateau);
  // The mean of n iid values is N(mu, expected^2); 4 standard errors.
  EXPECT_NEAR(b.mean, mu, 4.0 * expected);
  // The relative spread of e_k is 1/sqrt(2(m_k - 1)): 0.3% at level 0, where uncorrelated data
  // settle, and still 9% at the coarsest level the rule may choose (m = 64 of 2^16 / 2^10), so
  // 10% holds wherever the plateau is found.
  EXPECT_NEAR(b.standard_error / expected, 1.0, 0.10);
}

TEST(BlockAverage, Ar1MatchesAsymptoticError) {
  const std::size_t n = std::size_t{1} << 18;
  const double rho = 0.9;
  const BlockAverage b = block_average(ar1(n, rho, 7));
  // Var(mean) -> (sigma^2 / n) (1 + rho) / (1 - rho) for an AR(1) of unit variance, i.e. 2 tau_int
  // with tau_int = (1 + rho) / (2 (1 - rho)) = 9.5 samples.
  const double exact = std::sqrt((1.0 + rho) / (1.0 - rho) / static_cast<double>(n));
  EXPECT_TRUE(b.plateau);
  // The blocks must outlast the correlation time, and enough of them must remain, for the
  // blocking bias rho / ((1 - rho^2) b) and the estimate's own spread 1/sqrt(2(m - 1)) to be small.
  EXPECT_GE(b.block_size, 64u);
  EXPECT_GE(b.blocks, 512u);
  // At b >= 64 the bias is at most 4.74 / 64 = 7.4% (low); at m >= 512 the spread is at most 3.1%,
  // and 15% leaves room for the bias plus 2.5 spreads.
  EXPECT_NEAR(b.standard_error / exact, 1.0, 0.15);
  // The naive level-0 error misses the factor sqrt(2 tau_int) = sqrt(19) of the correlation.
  EXPECT_LT(b.levels.front().standard_error, 0.3 * exact);
}

TEST(BlockAverage, ShortCorrelatedSeriesHasNoPlateau) {
  // rho = 0.99 correlates over ~100 samples, more than the 64 of the series: every level's
  // estimate still grows, by about sqrt(2) per level.
  const std::size_t n = 64;
  const double rho = 0.99;
  const BlockAverage b = block_average(ar1(n, rho, 11));
  EXPECT_FALSE(b.plateau);
  EXPECT_EQ(b.blocks, kMinBlocks);  // no plateau: the coarsest level considered
  const double exact = std::sqrt((1.0 + rho) / (1.0 - rho) / static_cast<double>(n));
  EXPECT_LT(b.standard_error, exact);  // only a lower bound
}

TEST(BlockAverage, HandComputedLevels) {
  // {1, 2, 3, 4}: mean 2.5, c_0 = (2.25 + 0.25 + 0.25 + 2.25) / 4 = 1.25, e_0 = sqrt(1.25 / 3);
  // level 1 is {1.5, 3.5}: c_1 = 1, e_1 = sqrt(1 / 1).
  const std::vector<double> x = {1.0, 2.0, 3.0, 4.0};
  const BlockAverage b = block_average(x);
  EXPECT_DOUBLE_EQ(b.mean, 2.5);
  ASSERT_EQ(b.levels.size(), 2u);
  EXPECT_EQ(b.levels[0].blocks, 4u);
  EXPECT_EQ(b.levels[0].block_size, 1u);
  EXPECT_DOUBLE_EQ(b.levels[0].standard_error, std::sqrt(1.25 / 3.0));
  EXPECT_DOUBLE_EQ(b.levels[0].error_of_error, std::sqrt(1.25 / 3.0) / std::sqrt(6.0));
  EXPECT_EQ(b.levels[1].blocks, 2u);
  EXPECT_EQ(b.levels[1].block_size, 2u);
  EXPECT_DOUBLE_EQ(b.levels[1].standard_error, 1.0);
  // Fewer than kMinBlocks blocks beyond level 0: level 0 it is, and no plateau.
  EXPECT_FALSE(b.plateau);
  EXPECT_DOUBLE_EQ(b.standard_error, b.levels[0].standard_error);

  // An odd length: the mean uses all values, the last is dropped from level 1 on.
  // {1..5}: mean 3, c_0 = 10 / 5 = 2, e_0 = sqrt(2 / 4); level 1 {1.5, 3.5}: e_1 = 1.
  const std::vector<double> y = {1.0, 2.0, 3.0, 4.0, 5.0};
  const BlockAverage c = block_average(y);
  EXPECT_DOUBLE_EQ(c.mean, 3.0);
  ASSERT_EQ(c.levels.size(), 2u);
  EXPECT_DOUBLE_EQ(c.levels[0].standard_error, std::sqrt(0.5));
  EXPECT_DOUBLE_EQ(c.levels[1].standard_error, 1.0);
}

TEST(BlockAverage, ConstantSeriesHasZeroError) {
  const std::vector<double> x(256, 0.1);
  const BlockAverage b = block_average(x);
  EXPECT_EQ(b.mean, 0.1);  // exact: the deviations from the first value are all 0
  EXPECT_EQ(b.standard_error, 0.0);
  EXPECT_TRUE(b.plateau);
}

TEST(BlockAverage, TooFewValues) {
  const std::vector<double> none;
  const BlockAverage b0 = block_average(none);
  EXPECT_TRUE(std::isnan(b0.mean));
  EXPECT_TRUE(std::isnan(b0.standard_error));
  EXPECT_FALSE(b0.plateau);
  const std::vector<double> one = {3.0};
  const BlockAverage b1 = block_average(one);
  EXPECT_EQ(b1.mean, 3.0);
  EXPECT_TRUE(std::isnan(b1.standard_error));
  EXPECT_TRUE(b1.levels.empty());
  EXPECT_FALSE(b1.plateau);
}

TEST(BlockAverage, NonFiniteValuesThrow) {
  const std::vector<double> nan = {1.0, std::numeric_limits<double>::quiet_NaN(), 2.0};
  const std::vector<double> inf = {1.0, std::numeric_limits<double>::infinity()};
  EXPECT_THROW(block_average(nan), std::invalid_argument);
  EXPECT_THROW(block_average(inf), std::invalid_argument);
}

}  // namespace
}  // namespace granrheo::analysis
