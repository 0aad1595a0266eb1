#include "analysis/oscillatory.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "analysis/fit.hpp"

namespace granrheo::analysis {

namespace {

// (-1)^((n-1)/2) for odd n: T_n'(0) / n and sin(n pi / 2).
double odd_sign(int n) { return ((n - 1) / 2) % 2 == 0 ? 1.0 : -1.0; }

}  // namespace

OscillatoryResult analyze_oscillatory(const Series& s, const HarmonicOptions& options) {
  s.check();
  const double gamma0 = s.protocol.gamma0(), omega = s.protocol.omega();
  if (!(gamma0 > 0.0) || !(omega > 0.0)) {
    throw std::invalid_argument("analyze_oscillatory: gamma0 and omega must be positive");
  }
  const int nmax = options.nmax;
  const auto n = static_cast<Eigen::Index>(s.size());
  if (nmax < 1 || n <= 2 * nmax + 1) {
    throw std::invalid_argument("analyze_oscillatory: need nmax >= 1 and > 2 nmax + 1 samples");
  }
  OscillatoryResult r;
  const double span = s.t.back() - s.t.front();
  r.cycles = static_cast<int>(std::lround(span / s.protocol.period()));
  if (r.cycles < 1) throw std::invalid_argument("analyze_oscillatory: less than one cycle");

  // Design matrix [1, sin theta, cos theta, ..., sin nmax theta, cos nmax theta] with trapezoid
  // weights, so that on whole cycles of uniform samples the fit is the Fourier projection.
  Eigen::MatrixXd A(n, 2 * nmax + 1);
  Eigen::VectorXd y(n), w(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double theta = omega * s.t[k];
    A(i, 0) = 1.0;
    for (int m = 1; m <= nmax; ++m) {
      A(i, 2 * m - 1) = std::sin(m * theta);
      A(i, 2 * m) = std::cos(m * theta);
    }
    y(i) = s.S[k];
    const double left = i > 0 ? s.t[k] - s.t[k - 1] : 0.0;
    const double right = i + 1 < n ? s.t[k + 1] - s.t[k] : 0.0;
    w(i) = 0.5 * (left + right);
  }
  const LinearFit fit = linear_least_squares(A, y, w);
  r.residual_rms = fit.rms;
  r.S0 = fit.coef(0);
  const auto size = static_cast<std::size_t>(nmax) + 1;
  r.a.assign(size, 0.0);
  r.b.assign(size, 0.0);
  r.Gp.assign(size, 0.0);
  r.Gpp.assign(size, 0.0);
  r.e.assign(size, 0.0);
  r.v.assign(size, 0.0);
  for (int m = 1; m <= nmax; ++m) {
    const auto k = static_cast<std::size_t>(m);
    r.a[k] = fit.coef(2 * m - 1);
    r.b[k] = fit.coef(2 * m);
    if (m % 2 == 0) continue;  // even harmonics have no EHM counterpart
    const double sn = odd_sign(m);
    r.Gp[k] = -sn * r.b[k] / gamma0;  // EHM G'_n in our phase (derivation in the header)
    r.Gpp[k] = sn * r.a[k] / gamma0;  // EHM G''_n
    r.e[k] = sn * r.Gp[k];            // e_n = -b_n / gamma0
    r.v[k] = r.Gpp[k] / omega;        // v_n = eta'_n = G''_n / omega
    r.G_M += m * r.Gp[k];
    r.G_L += sn * r.Gp[k];
    r.eta_M += m * sn * r.v[k];
    r.eta_L += r.v[k];
  }
  r.G_storage = r.Gp[1];
  r.G_loss = r.Gpp[1];
  r.G_abs = std::hypot(r.G_storage, r.G_loss);
  r.tan_delta = r.G_loss / r.G_storage;
  const double I1 = std::hypot(r.a[1], r.b[1]);
  r.I3_I1 = nmax >= 3 ? std::hypot(r.a[3], r.b[3]) / I1 : 0.0;
  r.I5_I1 = nmax >= 5 ? std::hypot(r.a[5], r.b[5]) / I1 : 0.0;

  // W = closed-loop integral of S dgamma = int S gamma_dot dt: trapezoid rule in t (spectrally
  // accurate for smooth periodic data, unlike the polygon area), plus the closing interval
  // [t_last, t_first + m T] back to the first sample (empty for a closed window).
  double work = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (i + 1 < s.size()) {
      work +=
          0.5 * (s.S[i] * s.gamma_dot[i] + s.S[i + 1] * s.gamma_dot[i + 1]) * (s.t[i + 1] - s.t[i]);
    }
    r.S_max = std::max(r.S_max, std::abs(s.S[i] - r.S0));
  }
  const double closing = s.t.front() + r.cycles * s.protocol.period() - s.t.back();
  work += 0.5 * (s.S.back() * s.gamma_dot.back() + s.S.front() * s.gamma_dot.front()) * closing;
  r.energy_per_cycle = work / r.cycles;
  r.plastic_ratio = r.energy_per_cycle / (4.0 * gamma0 * r.S_max);  // (2 gamma0) (2 S_max)
  return r;
}

}  // namespace granrheo::analysis
