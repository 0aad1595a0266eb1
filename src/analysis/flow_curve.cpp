#include "analysis/flow_curve.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "analysis/search.hpp"

namespace granrheo::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Data {
  Eigen::VectorXd log_rate, stress, sqrt_weight;
};

struct LinearSolution {
  double S_c = 0.0, A = 0.0, chi2 = 0.0;
};

// Weighted linear least squares in (S_c, A) at fixed n. The gamma_dot^n column is divided by its
// largest entry so that both columns are of order 1 (gamma_dot^n spans many decades for small
// rates and large n), and rows by sigma_i, which turns the weighted problem into an ordinary one.
LinearSolution solve_linear(const Data& d, double n) {
  const Eigen::VectorXd power = (n * d.log_rate.array()).exp().matrix();
  const double scale = power.maxCoeff();
  Eigen::MatrixXd J(d.stress.size(), 2);
  J.col(0) = d.sqrt_weight;
  J.col(1) = d.sqrt_weight.cwiseProduct(power) / scale;
  const Eigen::VectorXd y = d.sqrt_weight.cwiseProduct(d.stress);
  const Eigen::VectorXd coef = J.colPivHouseholderQr().solve(y);
  return {coef(0), coef(1) / scale, (y - J * coef).squaredNorm()};
}

// (J^T W J)^-1 for J_i = (1, gamma_dot_i^n[, A gamma_dot_i^n ln gamma_dot_i]). Columns are scaled
// to unit norm before the QR (A P = Q R gives (A^T A)^-1 = P R^-1 R^-T P^T, as in fit.cpp), and
// the scaling undone after. All NaN when a column vanishes or J is rank-deficient.
Eigen::MatrixXd inverse_normal_matrix(const Data& d, double A, double n, bool exponent_free) {
  const Eigen::Index m = d.stress.size(), p = exponent_free ? 3 : 2;
  const Eigen::VectorXd power = (n * d.log_rate.array()).exp().matrix();
  Eigen::MatrixXd J(m, p);
  J.col(0) = d.sqrt_weight;
  J.col(1) = d.sqrt_weight.cwiseProduct(power);
  if (exponent_free) J.col(2) = A * J.col(1).cwiseProduct(d.log_rate);
  const Eigen::MatrixXd nan = Eigen::MatrixXd::Constant(p, p, kNaN);
  Eigen::VectorXd column_scale(p);
  for (Eigen::Index j = 0; j < p; ++j) {
    const double norm = J.col(j).norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) return nan;
    column_scale(j) = 1.0 / norm;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(J * column_scale.asDiagonal());
  if (qr.rank() < p) return nan;
  const Eigen::MatrixXd R = qr.matrixR().topLeftCorner(p, p).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd Rinv =
      R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  const auto& P = qr.colsPermutation();
  const Eigen::MatrixXd scaled = P * (Rinv * Rinv.transpose()) * P.transpose();
  return column_scale.asDiagonal() * scaled * column_scale.asDiagonal();
}

struct ExponentSearch {
  double n = 0.0;
  bool at_edge = false;
};

// Coarse log scan of [exponent_min, exponent_max], then golden section in u = log n on the best
// scan point's neighbours (analysis/search.hpp, as model_fit.cpp's yield-strain search).
ExponentSearch search_exponent(const Data& d, const HerschelBulkleyOptions& opt) {
  const auto chi2 = [&](double u) { return solve_linear(d, std::exp(u)).chi2; };
  const double u0 = std::log(opt.exponent_min), u1 = std::log(opt.exponent_max);
  const ScanGoldenResult search =
      scan_and_golden_section(chi2, u0, u1, opt.scan_points, opt.tolerance);
  // Rounding noise in a flat chi^2 can leave the search worse than the scan.
  const double u = search.value > search.scan_value ? search.scan_u : search.u;
  // The search cannot leave the bracket, so a minimum beyond it ends within the final width of
  // an end.
  const bool at_edge = u - u0 <= 2.0 * opt.tolerance || u1 - u <= 2.0 * opt.tolerance;
  return {std::exp(u), at_edge};
}

void check_inputs(std::span<const double> rates, std::span<const double> stresses,
                  std::span<const double> errors, const HerschelBulkleyOptions& opt) {
  if (stresses.size() != rates.size() || (!errors.empty() && errors.size() != rates.size())) {
    throw std::invalid_argument(
        "fit_herschel_bulkley: rates, stresses and errors differ in length");
  }
  for (const double r : rates) {
    if (!(r > 0.0 && std::isfinite(r))) {
      throw std::invalid_argument("fit_herschel_bulkley: rate not positive and finite");
    }
  }
  for (const double s : stresses) {
    if (!std::isfinite(s)) throw std::invalid_argument("fit_herschel_bulkley: non-finite stress");
  }
  std::size_t zeros = 0;
  for (const double e : errors) {
    if (!(e >= 0.0 && std::isfinite(e))) {
      throw std::invalid_argument("fit_herschel_bulkley: error negative or non-finite");
    }
    zeros += e == 0.0 ? 1 : 0;
  }
  if (zeros != 0 && zeros != errors.size()) {
    throw std::invalid_argument("fit_herschel_bulkley: some errors are 0 but not all");
  }
  if (opt.fixed_exponent) {
    if (!(*opt.fixed_exponent > 0.0 && std::isfinite(*opt.fixed_exponent))) {
      throw std::invalid_argument("fit_herschel_bulkley: fixed exponent not positive and finite");
    }
  } else if (!(opt.exponent_min > 0.0 && opt.exponent_max > opt.exponent_min &&
               std::isfinite(opt.exponent_max)) ||
             opt.scan_points < 3 || !(opt.tolerance > 0.0)) {
    throw std::invalid_argument(
        "fit_herschel_bulkley: need 0 < exponent_min < exponent_max, scan_points >= 3, "
        "tolerance > 0");
  }
}

}  // namespace

HerschelBulkleyFit fit_herschel_bulkley(std::span<const double> rates,
                                        std::span<const double> stresses,
                                        std::span<const double> errors,
                                        const HerschelBulkleyOptions& options) {
  check_inputs(rates, stresses, errors, options);
  HerschelBulkleyFit fit;
  const std::size_t m = rates.size();
  fit.points = m;
  fit.exponent_fixed = options.fixed_exponent.has_value();
  fit.unit_weights = errors.empty() ||
                     std::all_of(errors.begin(), errors.end(), [](double e) { return e == 0.0; });
  std::vector<double> sorted(rates.begin(), rates.end());
  std::sort(sorted.begin(), sorted.end());
  fit.distinct_rates =
      static_cast<std::size_t>(std::unique(sorted.begin(), sorted.end()) - sorted.begin());

  const std::size_t parameters = fit.exponent_fixed ? 2 : 3;
  if (m < parameters + 1) {
    fit.reason = fit.exponent_fixed ? "fewer than 3 points for S_c and A at fixed n"
                                    : "fewer than 4 points for S_c, A and n";
    return fit;
  }
  if (fit.distinct_rates < 3) {
    fit.reason = "fewer than 3 distinct rates";
    return fit;
  }

  Data d{Eigen::VectorXd(m), Eigen::VectorXd(m), Eigen::VectorXd(m)};
  for (std::size_t i = 0; i < m; ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    d.log_rate(row) = std::log(rates[i]);
    d.stress(row) = stresses[i];
    d.sqrt_weight(row) = fit.unit_weights ? 1.0 : 1.0 / errors[i];
  }

  bool at_edge = false;
  if (fit.exponent_fixed) {
    fit.n = *options.fixed_exponent;
  } else {
    const ExponentSearch found = search_exponent(d, options);
    fit.n = found.n;
    at_edge = found.at_edge;
  }
  const LinearSolution lin = solve_linear(d, fit.n);
  fit.S_c = lin.S_c;
  fit.A = lin.A;
  fit.chi2 = lin.chi2;
  fit.dof = m - parameters;
  fit.reduced_chi2 = fit.chi2 / static_cast<double>(fit.dof);

  fit.covariance = inverse_normal_matrix(d, fit.A, fit.n, !fit.exponent_fixed);
  if (fit.unit_weights) fit.covariance *= fit.reduced_chi2;
  fit.S_c_error = std::sqrt(fit.covariance(0, 0));
  fit.A_error = std::sqrt(fit.covariance(1, 1));
  fit.n_error = fit.exponent_fixed ? 0.0 : std::sqrt(fit.covariance(2, 2));

  if (at_edge) {
    fit.reason = "chi2(n) minimum at an end of the exponent bracket";
  } else if (!(fit.A > 0.0)) {
    fit.reason = "A <= 0: the stress does not rise with the rate";
  } else if (!(std::isfinite(fit.S_c_error) && std::isfinite(fit.A_error) &&
               std::isfinite(fit.n_error))) {
    fit.reason = "degenerate Jacobian: standard errors not finite";
  } else if (fit.n_error > fit.n) {
    fit.reason = "relative standard error of n above 1";
  }
  fit.determined = fit.reason.empty();
  return fit;
}

}  // namespace granrheo::analysis
