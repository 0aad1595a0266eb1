// The strain protocol: the imposed shear strain gamma(t) and its rate, as a list of segments.
// One type serves the engine (the Lees-Edwards boundary follows strain(t) and strain_rate(t)),
// the output rows (cycle, transient flag), the constitutive models and the analysis (each
// segment is one measured point of a sweep).
//
// A segment is one of two shapes, starting at t_begin from the strain gamma_begin:
//   cosine (paper eqs. (5)-(6), with the typo gamma_dot_0 -> gamma_0 of eq. (6) corrected):
//     gamma(t)     = gamma_begin + gamma0 (1 - cos(omega tau)),   tau = t - t_begin,
//     gamma_dot(t) = gamma0 omega sin(omega tau);
//   linear:
//     gamma(t)     = gamma_begin + rate tau,   gamma_dot(t) = rate.
// A cosine segment of whole cycles ends where it began, at rest (gamma_dot = 0), so the points
// of an amplitude or frequency sweep join continuously in strain and rate. The protocols:
//   oscillatory      one cosine segment (gamma0 = 0: the packing at rest, for its residual
//                    stress and aging);
//   steady           one linear segment of rate `rate` up to the total strain; the Lees-Edwards
//                    strain grows without bound;
//   relaxation       a step strain: a linear ramp to gamma0 over ramp_time, then a hold
//                    (rate 0) for `duration`;
//   amplitude-sweep  cosine segments of increasing gamma0 at one omega, `cycles` each;
//   frequency-sweep  cosine segments of decreasing omega at one gamma0, `cycles` each.
// Rows before a segment's transient_end are transient (dropped by the analysis).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace granrheo {

enum class StrainShape { cosine, linear };

struct StrainSegment {
  StrainShape shape = StrainShape::cosine;
  double t_begin = 0.0;
  double t_end = 0.0;
  double gamma_begin = 0.0;    // the strain at t_begin
  double gamma0 = 0.0;         // cosine: amplitude
  double omega = 0.0;          // cosine: angular frequency
  double rate = 0.0;           // linear: strain rate
  double transient_end = 0.0;  // rows with t < transient_end are transient
  double cycles = 0.0;         // cosine: periods in the segment
  double transient_cycles = 0.0;
  std::int64_t cycles_before = 0;  // whole periods of the cosine segments before this one

  double period() const { return 2.0 * std::numbers::pi / omega; }
  double strain(double t) const {
    const double tau = t - t_begin;
    return shape == StrainShape::cosine ? gamma_begin + gamma0 * (1.0 - std::cos(omega * tau))
                                        : gamma_begin + rate * tau;
  }
  double strain_rate(double t) const {
    return shape == StrainShape::cosine ? gamma0 * omega * std::sin(omega * (t - t_begin)) : rate;
  }
};

class StrainProtocol {
 public:
  StrainProtocol() = default;

  // Builders; each checks only what makes the protocol well defined (positive times, finite
  // values) and throws std::invalid_argument otherwise; io/config.cpp words the user's errors.
  static StrainProtocol oscillatory(double gamma0, double omega, double cycles = 1.0,
                                    double transient_cycles = 0.0) {
    StrainProtocol p("oscillatory");
    p.add_cosine(gamma0, omega, cycles, transient_cycles);
    return p;
  }
  static StrainProtocol steady(double rate, double strain, double transient_strain) {
    if (!(rate > 0.0 && strain > 0.0 && transient_strain >= 0.0)) {
      throw std::invalid_argument("steady: rate and strain must be > 0, transient_strain >= 0");
    }
    StrainProtocol p("steady");
    const double duration = strain / rate;
    p.add_linear(rate, duration, std::min(transient_strain / rate, duration));
    return p;
  }
  static StrainProtocol relaxation(double gamma0, double ramp_time, double duration) {
    if (!(ramp_time > 0.0 && duration > 0.0 && std::isfinite(gamma0))) {
      throw std::invalid_argument("relaxation: ramp_time and duration must be > 0");
    }
    StrainProtocol p("relaxation");
    p.add_linear(gamma0 / ramp_time, ramp_time, ramp_time);  // the ramp is transient
    p.add_linear(0.0, duration, 0.0);
    return p;
  }
  // One cosine segment per amplitude (amplitude sweep) or per frequency (frequency sweep).
  static StrainProtocol sweep(const std::string& kind, const std::vector<double>& gamma0,
                              const std::vector<double>& omega, double cycles,
                              double transient_cycles) {
    if (gamma0.size() != omega.size() || gamma0.empty()) {
      throw std::invalid_argument("sweep: one gamma0 and one omega per point");
    }
    StrainProtocol p(kind);
    for (std::size_t i = 0; i < gamma0.size(); ++i) {
      p.add_cosine(gamma0[i], omega[i], cycles, transient_cycles);
    }
    return p;
  }

  const std::string& kind() const { return kind_; }
  const std::vector<StrainSegment>& segments() const { return segments_; }
  double duration() const { return segments_.empty() ? 0.0 : segments_.back().t_end; }

  // The segment holding t: the last one with t_begin <= t (the first for t < 0, the last past
  // the end). A linear scan: protocols have few segments and one lookup per step. Needs at
  // least one segment.
  const StrainSegment& segment_at(double t) const {
    std::size_t i = 0;
    while (i + 1 < segments_.size() && segments_[i + 1].t_begin <= t) ++i;
    return segments_[i];
  }
  std::size_t segment_index(double t) const {
    return static_cast<std::size_t>(&segment_at(t) - segments_.data());
  }
  // A protocol without segments (a Series that carries none) is no strain at all.
  double strain(double t) const { return segments_.empty() ? 0.0 : segment_at(t).strain(t); }
  // At the start of a segment after another (the end of a step strain's ramp, say) the rate is
  // the mean of its two sides: the leapfrog's SLLOD term then stays second order across the
  // kink, where either one-sided value makes it first order. A step time n dt that should land
  // on the kink may miss it by an ulp (3 x 0.2 = 0.6000000000000001), so "at" is within 1e-9
  // of a step, relative.
  double strain_rate(double t) const {
    if (segments_.empty()) return 0.0;
    const std::size_t i = segment_index(t);
    const auto at_start = [&](std::size_t k) {
      return k > 0 && k < segments_.size() &&
             std::abs(t - segments_[k].t_begin) <= 1e-9 * std::abs(segments_[k].t_begin);
    };
    for (const std::size_t k : {i, i + 1}) {
      if (at_start(k)) {
        return 0.5 * (segments_[k - 1].strain_rate(t) + segments_[k].strain_rate(t));
      }
    }
    return segments_[i].strain_rate(t);
  }
  // Whole periods completed at t, over all cosine segments; 0 for a linear protocol.
  std::int64_t cycle(double t) const {
    if (segments_.empty()) return 0;
    const StrainSegment& s = segment_at(t);
    if (s.shape != StrainShape::cosine) return s.cycles_before;
    return s.cycles_before + static_cast<std::int64_t>(std::floor((t - s.t_begin) / s.period()));
  }
  bool transient(double t) const { return !segments_.empty() && t < segment_at(t).transient_end; }

  // The first cosine segment's amplitude and frequency (0 when there is none): the oscillatory
  // protocol's gamma0 and omega.
  double gamma0() const {
    for (const StrainSegment& s : segments_) {
      if (s.shape == StrainShape::cosine) return s.gamma0;
    }
    return 0.0;
  }
  double omega() const {
    for (const StrainSegment& s : segments_) {
      if (s.shape == StrainShape::cosine) return s.omega;
    }
    return 0.0;
  }
  double period() const { return 2.0 * std::numbers::pi / omega(); }
  bool periodic() const { return omega() > 0.0; }

  // The times in (t0, t1] where the strain may turn or change its law: the segment starts and
  // the cosine reversals t_begin + k pi / omega. Between two of them the strain is monotone.
  std::vector<double> breakpoints(double t0, double t1) const {
    std::vector<double> out;
    for (const StrainSegment& s : segments_) {
      if (s.t_begin > t0 && s.t_begin <= t1) out.push_back(s.t_begin);
      if (s.shape != StrainShape::cosine || !(s.omega > 0.0)) continue;
      const double half = std::numbers::pi / s.omega;
      const double begin = std::max(t0, s.t_begin);
      const double end = std::min(t1, s.t_end);
      for (auto k = static_cast<std::int64_t>(std::floor((begin - s.t_begin) / half)) + 1;; ++k) {
        const double t = s.t_begin + static_cast<double>(k) * half;
        if (t > end) break;
        if (t > t0) out.push_back(t);
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

 private:
  explicit StrainProtocol(std::string kind) : kind_(std::move(kind)) {}

  double next_strain() const {
    return segments_.empty() ? 0.0 : segments_.back().strain(segments_.back().t_end);
  }
  double next_time() const { return duration(); }

  void add_cosine(double gamma0, double omega, double cycles, double transient_cycles) {
    if (!(gamma0 >= 0.0 && std::isfinite(gamma0) && omega > 0.0 && std::isfinite(omega) &&
          cycles > 0.0 && transient_cycles >= 0.0)) {
      throw std::invalid_argument("oscillatory: gamma0 >= 0, omega > 0 and cycles > 0 expected");
    }
    StrainSegment s;
    s.shape = StrainShape::cosine;
    s.t_begin = next_time();
    s.gamma_begin = next_strain();
    s.gamma0 = gamma0;
    s.omega = omega;
    s.cycles = cycles;
    s.transient_cycles = transient_cycles;
    s.t_end = s.t_begin + cycles * s.period();
    s.transient_end = s.t_begin + transient_cycles * s.period();
    for (const StrainSegment& earlier : segments_) {
      if (earlier.shape == StrainShape::cosine) {
        s.cycles_before += static_cast<std::int64_t>(std::floor(earlier.cycles + 1e-9));
      }
    }
    segments_.push_back(s);
  }
  void add_linear(double rate, double duration, double transient_time) {
    StrainSegment s;
    s.shape = StrainShape::linear;
    s.t_begin = next_time();
    s.gamma_begin = next_strain();
    s.rate = rate;
    s.t_end = s.t_begin + duration;
    s.transient_end = s.t_begin + transient_time;
    segments_.push_back(s);
  }

  std::string kind_;
  std::vector<StrainSegment> segments_;
};

}  // namespace granrheo
