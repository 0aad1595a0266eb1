// The Herschel-Bulkley fit of a steady flow curve,
//   S(gamma_dot) = S_c + A gamma_dot^n,
// to points (gamma_dot_i > 0, S_i, sigma_i), sigma_i the standard error of S_i, by weighted least
// squares: minimise chi^2 = sum_i w_i (S_i - S(gamma_dot_i))^2 with w_i = 1 / sigma_i^2. Without
// errors (none given, or all 0) every w_i = 1 and `unit_weights` says so.
//
// At fixed n the model is linear in (S_c, A): one weighted linear least-squares solve. With n
// free the fit is a 1-D minimisation of the profile chi^2(n) = min over (S_c, A) (variable
// projection, Golub & Pereyra, SIAM J. Numer. Anal. 10, 413 (1973)): a coarse scan of
// `scan_points` log-spaced n in [exponent_min, exponent_max], then golden-section search in log n
// on the bracket around the best scan point down to a width `tolerance` in log n.
//
// Covariance of (S_c, A[, n]) from the Jacobian at the optimum, J_i = (1, gamma_dot_i^n,
// A gamma_dot_i^n ln gamma_dot_i) (the last column only with n free):
//   with errors:    Cov = (J^T W J)^-1, the errors taken as known (Press et al., Numerical
//                   Recipes, 3rd ed., sec. 15.5); reduced_chi2 tells whether they fit the scatter;
//   unit weights:   Cov = s^2 (J^T J)^-1 with s^2 = chi^2 / dof, the scatter estimated from the
//                   residuals, as linear_least_squares (fit.hpp) does.
// With n free the errors of S_c and A include their correlation with n.
//
// determined == false, with a one-line `reason`, when the data cannot determine the fit; the
// first rule that fails is reported:
//   1. fewer points than parameters + 1 (free n: 4, fixed n: 3): no residual left to judge it;
//   2. fewer than 3 distinct rates: a curve through two stress levels says nothing of its form;
//   3. free n: the chi^2(n) minimum lies at an end of [exponent_min, exponent_max];
//   4. A <= 0: no stress rising with rate, the exponent means nothing;
//   5. a standard error that is not finite (degenerate Jacobian);
//   6. free n: the relative standard error of n above 1.
// Rules 1-2 leave every value NaN; rules 3-6 report the values found.
//
// Throws std::invalid_argument for spans of different length, rates that are not positive and
// finite, non-finite stresses, errors that are negative or non-finite, errors of which some but
// not all are 0 (a zero error would be an infinite weight), and bad options.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>

namespace granrheo::analysis {

struct HerschelBulkleyOptions {
  std::optional<double> fixed_exponent;            // n held fixed (e.g. 2/5) when set; > 0
  double exponent_min = 0.01, exponent_max = 3.0;  // bracket for a free n
  int scan_points = 200;                           // coarse log scan of the bracket
  double tolerance = 1e-12;                        // final golden-section width in log n
};

struct HerschelBulkleyFit {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double S_c = kNaN, A = kNaN, n = kNaN;  // yield stress, amplitude, exponent
  double S_c_error = kNaN, A_error = kNaN;
  double n_error = kNaN;       // 0 when n is fixed
  Eigen::MatrixXd covariance;  // of (S_c, A) or (S_c, A, n), see header; empty for rules 1-2
  double chi2 = kNaN;          // sum_i w_i r_i^2
  std::size_t dof = 0;         // points - parameters; 0 for rules 1-2
  double reduced_chi2 = kNaN;  // chi2 / dof, NaN when dof == 0
  std::size_t points = 0;
  std::size_t distinct_rates = 0;
  bool exponent_fixed = false;
  bool unit_weights = false;  // no errors given: w_i = 1 and Cov scaled by chi2 / dof
  bool determined = false;
  std::string reason;  // why not determined; empty when determined
};

// `errors` empty means no errors (unit weights), as do errors that are all 0.
HerschelBulkleyFit fit_herschel_bulkley(std::span<const double> rates,
                                        std::span<const double> stresses,
                                        std::span<const double> errors = {},
                                        const HerschelBulkleyOptions& options = {});

}  // namespace granrheo::analysis
