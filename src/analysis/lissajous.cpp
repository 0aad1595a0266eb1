#include "analysis/lissajous.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace granrheo::analysis {

std::vector<PhaseBin> phase_bins(std::span<const Series> samples, double t_begin, double t_end,
                                 int bins) {
  if (bins < 1) throw std::invalid_argument("phase_bins: bins must be >= 1");
  constexpr double two_pi = 2.0 * std::numbers::pi;
  const double width = two_pi / bins;
  const auto nb = static_cast<std::size_t>(bins);
  std::vector<double> sum_gamma(nb, 0.0);
  std::vector<std::vector<double>> stress(nb);  // kept for a two-pass (stable) variance
  for (const Series& s : samples) {
    s.check();
    if (!(s.protocol.omega() > 0.0)) throw std::invalid_argument("phase_bins: omega must be > 0");
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (!(s.t[i] >= t_begin && s.t[i] < t_end)) continue;
      double theta = std::fmod(s.protocol.omega() * s.t[i], two_pi);
      if (theta < 0.0) theta += two_pi;
      // min() guards theta a rounding step below 2 pi landing in bin `bins`.
      const auto k = std::min(static_cast<std::size_t>(theta / width), nb - 1);
      sum_gamma[k] += s.gamma[i];
      stress[k].push_back(s.S[i]);
    }
  }
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<PhaseBin> out(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    PhaseBin& b = out[k];
    b.theta_begin = static_cast<double>(k) * width;
    b.theta_end = static_cast<double>(k + 1) * width;
    b.count = stress[k].size();
    const auto c = static_cast<double>(b.count);
    b.gamma_mean = b.count > 0 ? sum_gamma[k] / c : nan;
    double sum_S = 0.0;
    for (double x : stress[k]) sum_S += x;
    b.S_mean = b.count > 0 ? sum_S / c : nan;
    if (b.count < 2) {
      b.S_stderr = nan;
      continue;
    }
    double ss = 0.0;
    for (double x : stress[k]) ss += (x - b.S_mean) * (x - b.S_mean);
    b.S_stderr = std::sqrt(ss / (c - 1.0)) / std::sqrt(c);
  }
  return out;
}

}  // namespace granrheo::analysis
