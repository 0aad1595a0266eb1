#include "analysis/block_average.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace granrheo::analysis {

namespace {

double mean_of(const std::vector<double>& x) {
  double sum = 0.0;
  for (const double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

// e_k and d_k of one level (FP eqs. (28)-(29)); needs m >= 2.
BlockLevel level_of(const std::vector<double>& x, std::size_t block_size) {
  const double m = static_cast<double>(x.size());
  const double xbar = mean_of(x);
  double ss = 0.0;
  for (const double v : x) ss += (v - xbar) * (v - xbar);
  const double c = ss / m;
  BlockLevel level;
  level.block_size = block_size;
  level.blocks = x.size();
  level.standard_error = std::sqrt(c / (m - 1.0));
  level.error_of_error = level.standard_error / std::sqrt(2.0 * (m - 1.0));
  return level;
}

}  // namespace

BlockAverage block_average(std::span<const double> values) {
  for (const double v : values) {
    if (!std::isfinite(v)) throw std::invalid_argument("block_average: non-finite value");
  }
  BlockAverage out;
  out.samples = values.size();
  if (values.empty()) {
    out.mean = out.standard_error = out.error_of_error = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  // Shifting by the first value keeps the deviations exact for a constant series and avoids
  // cancellation when the mean is large against the fluctuations.
  const double shift = values.front();
  std::vector<double> x(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) x[i] = values[i] - shift;
  out.mean = shift + mean_of(x);
  if (values.size() < 2) {
    out.standard_error = out.error_of_error = std::numeric_limits<double>::quiet_NaN();
    out.block_size = out.blocks = 1;
    return out;
  }

  for (std::size_t block_size = 1; x.size() >= 2; block_size *= 2) {
    out.levels.push_back(level_of(x, block_size));
    const std::size_t half = x.size() / 2;
    for (std::size_t i = 0; i < half; ++i) x[i] = 0.5 * (x[2 * i] + x[2 * i + 1]);
    x.resize(half);
  }

  // Last level with enough blocks; level 0 when even it has fewer (then no plateau).
  std::size_t last = 0;
  while (last + 1 < out.levels.size() && out.levels[last + 1].blocks >= kMinBlocks) ++last;
  const auto settled = [&](std::size_t k, std::size_t j) {
    return out.levels[j].standard_error <=
           out.levels[k].standard_error + kPlateauTolerance * out.levels[j].error_of_error;
  };
  std::size_t chosen = last;
  for (std::size_t k = 0; k + 2 <= last; ++k) {
    if (settled(k, k + 1) && settled(k, k + 2)) {
      chosen = k;
      out.plateau = true;
      break;
    }
  }
  const BlockLevel& level = out.levels[chosen];
  out.standard_error = level.standard_error;
  out.error_of_error = level.error_of_error;
  out.block_size = level.block_size;
  out.blocks = level.blocks;
  return out;
}

}  // namespace granrheo::analysis
