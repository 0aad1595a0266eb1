// Deterministic random numbers for the tests, the same on every platform.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace granrheo::testing {

// Standard normal deviates by the Box-Muller transform of mt19937_64 output, written out because
// std::normal_distribution is implementation-defined and would tie the test data to libstdc++.
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : engine_(seed) {}
  double operator()() {
    const double radius = std::sqrt(-2.0 * std::log(uniform()));
    return radius * std::cos(2.0 * std::numbers::pi * uniform());
  }

 private:
  // In (0, 1): the top 53 bits, offset by half a step so that log() never sees 0.
  double uniform() { return (static_cast<double>(engine_() >> 11) + 0.5) * 0x1p-53; }
  std::mt19937_64 engine_;
};

}  // namespace granrheo::testing
