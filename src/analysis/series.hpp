// A sampled stress/strain time series and the strain protocol that drove it
// (core/strain_protocol.hpp: the one protocol type of the engine, the models and the analysis).
#pragma once

#include <cstddef>
#include <vector>

#include "core/strain_protocol.hpp"

namespace granrheo::analysis {

using Protocol = StrainProtocol;

// One sample (one run) of the time series: t, gamma, gamma_dot and shear stress S, all the same
// length, t increasing (uniform spacing is expected but only the harmonic fit's weights and the
// energy integral look at the spacing, and both accept any increasing t).
struct Series {
  Protocol protocol;
  std::vector<double> t, gamma, gamma_dot, S;

  std::size_t size() const { return t.size(); }
  // Throws std::invalid_argument unless the four vectors have equal length and t increases.
  void check() const;
};

// Samples t_i = t0 + i dt, i = 0..count-1, of the protocol; S is zero-filled.
Series sample_protocol(const Protocol& protocol, double dt, std::size_t count, double t0 = 0.0);

// The samples of `s` with t_begin <= t < t_end (t_end may be +inf), same protocol.
Series select_window(const Series& s, double t_begin, double t_end);

}  // namespace granrheo::analysis
