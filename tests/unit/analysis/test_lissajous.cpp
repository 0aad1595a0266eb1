// Phase binning on a hand-built two-sample set.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "analysis/lissajous.hpp"

namespace granrheo::analysis {
namespace {

// omega = 2 pi (T = 1), samples at t = c + (k + 1/2)/4 for cycles c = 0, 1 and quarter bins
// k = 0..3, plus one point at t = 2.125 outside the window [0, 2). In bin k sample j, cycle c has
//   S = 10 k + v[j][c],  v = {{1, 2}, {3, 6}},   gamma = gamma_protocol(t) + 0.1 j.
// Per bin the pooled values are 10k + {1, 2, 3, 6}: mean 10k + 3, squared deviations
// 4 + 1 + 0 + 9 = 14, sample variance 14/3, standard error sqrt(14/3)/sqrt(4) = sqrt(14/12).
// The protocol strain repeats each cycle, so the mean strain is gamma(t_k) + 0.05.
TEST(Lissajous, TwoSamplesMeansAndStandardErrors) {
  const Protocol p = Protocol::oscillatory(1.0, 2.0 * std::numbers::pi);
  const double v[2][2] = {{1.0, 2.0}, {3.0, 6.0}};
  std::vector<Series> samples(2);
  for (std::size_t j = 0; j < 2; ++j) {
    Series& s = samples[j];
    s.protocol = p;
    for (int c = 0; c <= 2; ++c) {
      for (int k = 0; k < 4; ++k) {
        if (c == 2 && k > 0) break;
        const double t = c + (k + 0.5) / 4.0;
        s.t.push_back(t);
        s.gamma.push_back(p.strain(t) + 0.1 * static_cast<double>(j));
        s.gamma_dot.push_back(p.strain_rate(t));
        s.S.push_back(10.0 * k + (c < 2 ? v[j][c] : 1000.0));  // the outlier must be excluded
      }
    }
  }
  const std::vector<PhaseBin> bins = phase_bins(samples, 0.0, 2.0, 4);
  ASSERT_EQ(bins.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    const PhaseBin& b = bins[static_cast<std::size_t>(k)];
    EXPECT_EQ(b.count, 4u);
    EXPECT_NEAR(b.theta_begin, k * std::numbers::pi / 2.0, 1e-15);
    EXPECT_NEAR(b.S_mean, 10.0 * k + 3.0, 1e-12);
    EXPECT_NEAR(b.S_stderr, std::sqrt(14.0 / 12.0), 1e-12);
    EXPECT_NEAR(b.gamma_mean, p.strain((k + 0.5) / 4.0) + 0.05, 1e-12);
  }
}

// A bin with one point has a mean but no standard error; an empty bin has neither. Negative
// times wrap into [0, 2 pi): t = -0.1 with T = 1 is theta = 0.9 * 2 pi, the last of two bins.
TEST(Lissajous, SparseBinsAndNegativeTime) {
  Series s{Protocol::oscillatory(1.0, 2.0 * std::numbers::pi), {-0.1}, {0.3}, {0.0}, {5.0}};
  const std::vector<PhaseBin> bins = phase_bins(std::span<const Series>(&s, 1), -1.0, 1.0, 2);
  EXPECT_EQ(bins[0].count, 0u);
  EXPECT_TRUE(std::isnan(bins[0].S_mean));
  EXPECT_EQ(bins[1].count, 1u);
  EXPECT_DOUBLE_EQ(bins[1].S_mean, 5.0);
  EXPECT_DOUBLE_EQ(bins[1].gamma_mean, 0.3);
  EXPECT_TRUE(std::isnan(bins[1].S_stderr));
  EXPECT_THROW(phase_bins(std::span<const Series>(&s, 1), 0.0, 1.0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace granrheo::analysis
