#include "analysis/series.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace granrheo::analysis {

void Series::check() const {
  const std::size_t n = t.size();
  if (gamma.size() != n || gamma_dot.size() != n || S.size() != n) {
    throw std::invalid_argument("Series: t, gamma, gamma_dot and S differ in length");
  }
  for (std::size_t i = 1; i < n; ++i) {
    if (!(t[i] > t[i - 1])) throw std::invalid_argument("Series: t is not increasing");
  }
}

Series sample_protocol(const Protocol& protocol, double dt, std::size_t count, double t0) {
  Series s{protocol, {}, {}, {}, std::vector<double>(count, 0.0)};
  s.t.reserve(count);
  s.gamma.reserve(count);
  s.gamma_dot.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    // t0 + i dt rather than accumulating, so long series do not drift.
    const double t = t0 + static_cast<double>(i) * dt;
    s.t.push_back(t);
    s.gamma.push_back(protocol.strain(t));
    s.gamma_dot.push_back(protocol.strain_rate(t));
  }
  return s;
}

Series select_window(const Series& s, double t_begin, double t_end) {
  Series out{s.protocol, {}, {}, {}, {}};
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.t[i] >= t_begin && s.t[i] < t_end) {
      out.t.push_back(s.t[i]);
      out.gamma.push_back(s.gamma[i]);
      out.gamma_dot.push_back(s.gamma_dot[i]);
      out.S.push_back(s.S[i]);
    }
  }
  return out;
}

}  // namespace granrheo::analysis
