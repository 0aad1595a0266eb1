#include "analysis/model_fit.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "analysis/fit.hpp"
#include "analysis/search.hpp"

namespace granrheo::analysis {

namespace {

enum class Kind { kelvin_voigt, bingham, otsuki_hayakawa };

// Design matrix and data for one model at one gamma_c (ignored by kelvin-voigt).
struct Problem {
  Kind kind;
  std::span<const Series> series;
  const FitOptions& opt;

  std::pair<Eigen::MatrixXd, Eigen::VectorXd> design(double gamma_c) const {
    Eigen::Index rows = 0;
    for (const Series& s : series) {
      for (double t : s.t) rows += t >= opt.t_begin ? 1 : 0;
    }
    const Eigen::Index cols = opt.offset ? 3 : 2;
    Eigen::MatrixXd A(rows, cols);
    Eigen::VectorXd y(rows);
    Eigen::Index r = 0;
    for (const Series& s : series) {
      const std::vector<double> ge =
          kind == Kind::kelvin_voigt ? s.gamma : elastic_strain(s, gamma_c);
      for (std::size_t i = 0; i < s.size(); ++i) {
        if (!(s.t[i] >= opt.t_begin)) continue;
        const double rate = s.gamma_dot[i];
        A(r, 0) = ge[i];  // G gamma (eq. (8)) or G gamma_E (eqs. (9), (16))
        if (kind == Kind::kelvin_voigt) {
          A(r, 1) = rate;  // eta gamma_dot, eq. (8)
        } else if (kind == Kind::bingham) {
          A(r, 1) = bingham_yielded(ge[i], rate, gamma_c) ? rate : 0.0;  // once yielded, eq. (9)
        } else {
          A(r, 1) = signed_power(rate, opt.exponent);  // eta' sgn |gamma_dot|^p, eq. (16)
        }
        if (opt.offset) A(r, 2) = 1.0;
        y(r++) = s.S[i];
      }
    }
    return {A, y};
  }
  LinearFit solve(double gamma_c) const {
    const auto [A, y] = design(gamma_c);
    return linear_least_squares(A, y);
  }
  // The search tolerates a degenerate design (e.g. gamma_c so large that nothing yields, a zero
  // column): the pivoted QR then drops the column and the RSS is still the profile's.
  double rss(double gamma_c) const {
    const auto [A, y] = design(gamma_c);
    return (A * A.colPivHouseholderQr().solve(y) - y).squaredNorm();
  }
};

struct Search {
  double gamma_c, bracket;
};

// Coarse log scan, then golden section in u = log(gamma_c) on the best point's neighbours.
Search search_gamma_c(const Problem& pb, const FitOptions& opt) {
  if (!(opt.gamma_c_min > 0.0 && opt.gamma_c_max > opt.gamma_c_min) || opt.scan_points < 3) {
    throw std::invalid_argument("fit_model: need 0 < gamma_c_min < gamma_c_max, scan_points >= 3");
  }
  const double u0 = std::log(opt.gamma_c_min), u1 = std::log(opt.gamma_c_max);
  const ScanGoldenResult search = scan_and_golden_section(
      [&pb](double u) { return pb.rss(std::exp(u)); }, u0, u1, opt.scan_points, opt.tolerance);
  // Keep the scan point if the golden search ended worse (a jump in the Bingham RSS).
  const double gc =
      search.value <= search.scan_value ? std::exp(search.u) : std::exp(search.scan_u);
  return {gc, std::exp(search.b) - std::exp(search.a)};
}

}  // namespace

ModelFit fit_model(std::string_view name, std::span<const Series> series,
                   const FitOptions& options) {
  ModelFit out;
  out.model = make_model(name);
  const Kind kind = name == KelvinVoigt::name      ? Kind::kelvin_voigt
                    : name == ElasticBingham::name ? Kind::bingham
                                                   : Kind::otsuki_hayakawa;
  const Problem pb{kind, series, options};
  double gamma_c = 0.0, gamma_c_error = 0.0;
  if (kind != Kind::kelvin_voigt) {
    const Search found = search_gamma_c(pb, options);
    gamma_c = found.gamma_c;
    out.gamma_c_bracket = found.bracket;
  }
  const LinearFit lsq = pb.solve(gamma_c);
  out.rss = lsq.rss;
  out.residual_rms = lsq.rms;
  out.r2 = lsq.r2;
  out.n = lsq.n;

  const std::vector<std::string_view> names = out.model.parameter_names();
  out.model.set(names[0], lsq.coef(0));  // G
  out.model.set(names[1], lsq.coef(1));  // eta or eta_prime
  out.parameters.push_back({std::string(names[0]), lsq.coef(0), lsq.error(0)});
  out.parameters.push_back({std::string(names[1]), lsq.coef(1), lsq.error(1)});
  if (kind != Kind::kelvin_voigt) {
    // Profile curvature, see header; k = 2 linear (+ offset) + gamma_c.
    const double h = 1e-3 * gamma_c;
    const double curv = (pb.rss(gamma_c + h) - 2.0 * lsq.rss + pb.rss(gamma_c - h)) / (h * h);
    const double k = options.offset ? 4.0 : 3.0;
    const double s2 = lsq.rss / (static_cast<double>(lsq.n) - k);
    gamma_c_error =
        curv > 0.0 ? std::sqrt(2.0 * s2 / curv) : std::numeric_limits<double>::quiet_NaN();
    out.model.set("gamma_c", gamma_c);
    out.parameters.push_back({"gamma_c", gamma_c, gamma_c_error});
  }
  if (kind == Kind::otsuki_hayakawa) {
    out.model.set("p", options.exponent);
    out.parameters.push_back({"p", options.exponent, 0.0});  // held fixed
  }
  if (options.offset) out.parameters.push_back({"S0", lsq.coef(2), lsq.error(2)});
  return out;
}

}  // namespace granrheo::analysis
