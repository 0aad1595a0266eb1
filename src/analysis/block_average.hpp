// The mean of a correlated time series and its standard error by blocking (Flyvbjerg & Petersen,
// J. Chem. Phys. 91, 461 (1989)).
//
// Level 0 is the series itself, m_0 = n values. Level k+1 averages neighbouring pairs of level k,
//   x'_i = (x_{2i} + x_{2i+1}) / 2,  m_{k+1} = floor(m_k / 2)
// (an odd last value is dropped, as in FP), so level k holds blocks of 2^k consecutive samples.
// Blocking leaves the mean unchanged (but for dropped values) and makes neighbouring blocks ever
// less correlated. At each level the naive standard error of the mean, treating the blocks as
// independent,
//   e_k = sqrt(c_k / (m_k - 1)),  c_k = (1/m_k) sum_i (x_i - xbar_k)^2,
// is a lower bound on the true one that grows with k until the blocks are longer than the
// correlation time, then stays put. Its own standard error, for roughly Gaussian block means, is
//   d_k = e_k / sqrt(2 (m_k - 1)).
//
// Plateau rule (deterministic): only levels with m_k >= kMinBlocks = 16 blocks are considered
// (fewer leave e_k too uncertain to judge, d_k/e_k > 18%); call the last of them K. The chosen
// level is the smallest k <= K - 2 whose estimate the next two levels do not exceed by more than
// kPlateauTolerance = 1.5 times their own uncertainty,
//   e_j <= e_k + 1.5 d_j  for j = k+1, k+2,
// i.e. the estimate has stopped growing over a factor 4 in block size. d_j rather than d_k: the
// coarser level is the noisier one and dominates the noise of the difference (all levels come
// from the same data). Two levels rather than all later ones: the coarsest levels are so noisy
// that they would hide a real growth and let the rule stop too early. The factor 1.5 is one-sided:
// a level on a true plateau exceeds e_k + 1.5 d_j by chance in ~7% of the comparisons, so the
// rule seldom passes over the plateau to a noisier level. With 1 d_j it often would, and end on a
// coarse, noisy level; with 2 d_j nearly every AR(1) series of n = 1024 at rho = 0.9 (about 100
// integrated correlation times) would pass as a plateau, at an error ~30% low.
// `plateau` is true when such a k exists; the result is then e_k with its level. Otherwise (the
// estimate still grows at the coarsest levels, or n < 4 kMinBlocks leaves fewer than three levels
// to compare) the result is e_K, the coarsest level considered, `plateau` is false: the series is
// too short for its correlation time and the error is only a lower bound.
// Near the plateau e_k still lies below the true error by the blocking bias, which falls off as
// 1 / block size b (for AR(1) with coefficient rho, by rho / ((1 - rho^2) b) relative); the rule
// accepts a level once that bias is within ~1.5 d_j, so the result runs low by a few percent on a
// long series and more on a short one.
//
// Edge cases: fewer than 2 values give a NaN standard error (the mean of 1 value is the value, of
// none NaN) and no levels; a constant series gives exactly 0 at every level (the data are
// shifted by their first value, so the deviations are exactly 0). Non-finite values throw
// std::invalid_argument.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace granrheo::analysis {

// The fewest blocks a level may have to be considered for the plateau (see header).
inline constexpr std::size_t kMinBlocks = 16;
// How far, in units of its own uncertainty d_j, a coarser level may exceed a plateau (see header).
inline constexpr double kPlateauTolerance = 1.5;

struct BlockLevel {
  std::size_t block_size = 0;   // 2^k samples per block
  std::size_t blocks = 0;       // m_k
  double standard_error = 0.0;  // e_k, naive standard error of the mean at this level
  double error_of_error = 0.0;  // d_k = e_k / sqrt(2 (m_k - 1))
};

struct BlockAverage {
  double mean = 0.0;               // mean of all n values
  double standard_error = 0.0;     // e_k at the chosen level (NaN for n < 2)
  double error_of_error = 0.0;     // d_k at the chosen level
  std::size_t samples = 0;         // n
  std::size_t block_size = 0;      // 2^k at the chosen level
  std::size_t blocks = 0;          // m_k at the chosen level
  bool plateau = false;            // false: the standard error is a lower bound (see header)
  std::vector<BlockLevel> levels;  // every level with m_k >= 2, level 0 first
};

BlockAverage block_average(std::span<const double> values);

}  // namespace granrheo::analysis
