// Linear least squares and the Kelvin-Voigt fit.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/fit.hpp"

namespace granrheo::analysis {
namespace {

// y = 1 + 2x + eps r with r = (1, -1, -1, 1) orthogonal to both columns [1, x], x = 0..3: the
// fit is exactly (1, 2) and RSS = 4 eps^2. Textbook straight-line errors with
// s^2 = RSS/(n-2) = 2 eps^2 and Sxx = sum (x - 1.5)^2 = 5:
//   Var(slope) = s^2 / Sxx = 2 eps^2 / 5,  Var(intercept) = s^2 sum x^2 / (n Sxx) = 1.4 eps^2,
// and TSS = 4 Sxx + 4 eps^2 (cross term vanishes), so R^2 = 1 - 4 eps^2 / (20 + 4 eps^2).
TEST(Fit, StraightLineStandardErrors) {
  const double eps = 0.1;
  Eigen::MatrixXd A(4, 2);
  Eigen::VectorXd y(4);
  const double r[4] = {1, -1, -1, 1};
  for (int i = 0; i < 4; ++i) {
    A(i, 0) = 1.0;
    A(i, 1) = i;
    y(i) = 1.0 + 2.0 * i + eps * r[i];
  }
  const LinearFit f = linear_least_squares(A, y);
  EXPECT_NEAR(f.coef(0), 1.0, 1e-14);
  EXPECT_NEAR(f.coef(1), 2.0, 1e-14);
  EXPECT_NEAR(f.rss, 4 * eps * eps, 1e-14);
  EXPECT_NEAR(f.error(1), std::sqrt(0.4) * eps, 1e-14);
  EXPECT_NEAR(f.error(0), std::sqrt(1.4) * eps, 1e-14);
  EXPECT_NEAR(f.r2, 1.0 - 4 * eps * eps / (20 + 4 * eps * eps), 1e-14);
  EXPECT_NEAR(f.rms, eps, 1e-14);  // sqrt(4 eps^2 / 4)

  // A common weight rescales RSS but not the estimates or their errors.
  const LinearFit g = linear_least_squares(A, y, Eigen::VectorXd::Constant(4, 3.0));
  EXPECT_NEAR(g.coef(1), 2.0, 1e-14);
  EXPECT_NEAR(g.error(1), f.error(1), 1e-14);
  EXPECT_NEAR(g.rss, 3 * f.rss, 1e-14);

  EXPECT_THROW(linear_least_squares(A.leftCols(1).replicate(1, 2), y), std::invalid_argument);
  EXPECT_THROW(linear_least_squares(A.topRows(1), y.head(1)), std::invalid_argument);
}

// S = S0 + G gamma + eta gamma_dot on two frequencies is reproduced exactly: the parameters
// come back to rounding (1e-10 relative), R^2 = 1.
TEST(Fit, KelvinVoigtRecoversParameters) {
  const double S0 = 0.01, G = 0.5, eta = 3.0;
  std::vector<Series> runs;
  for (double omega : {0.1, 0.01}) {
    const Protocol p = Protocol::oscillatory(1e-4, omega);
    Series s = sample_protocol(p, p.period() / 100, 300);
    for (std::size_t i = 0; i < s.size(); ++i) s.S[i] = S0 + G * s.gamma[i] + eta * s.gamma_dot[i];
    runs.push_back(s);
  }
  const KelvinVoigtFit f = fit_kelvin_voigt(runs);
  EXPECT_NEAR(f.S0, S0, 1e-10 * S0);
  EXPECT_NEAR(f.G, G, 1e-10 * G);
  EXPECT_NEAR(f.eta, eta, 1e-10 * eta);
  EXPECT_NEAR(f.lsq.r2, 1.0, 1e-12);
  const KelvinVoigtFit no_offset = fit_kelvin_voigt(runs, false);
  EXPECT_EQ(no_offset.lsq.coef.size(), 2);
  EXPECT_EQ(no_offset.S0, 0.0);
}

}  // namespace
}  // namespace granrheo::analysis
