// Harmonic analysis against closed-form signals.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "analysis/oscillatory.hpp"

namespace granrheo::analysis {
namespace {

using std::numbers::pi;

// The protocol sampled at t_i = t0 + i dt with S(theta) from `stress`.
template <class F>
Series make_series(const Protocol& p, double dt, std::size_t count, double t0, F stress) {
  Series s = sample_protocol(p, dt, count, t0);
  for (std::size_t i = 0; i < s.size(); ++i) s.S[i] = stress(p.omega() * s.t[i]);
  return s;
}

// S = S0 + G'(gamma - gamma0) + (G''/w) gamma_dot = S0 - G' gamma0 cos th + G'' gamma0 sin th,
// so b_1 = -G' gamma0, a_1 = G'' gamma0 and nothing else: a band-limited signal, which the
// least-squares fit recovers exactly (to rounding) even with 97.3 samples per cycle and a window
// that is not an exact number of periods long.
TEST(Oscillatory, PureSinusoidExactModuli) {
  const Protocol p = Protocol::oscillatory(0.5, 0.3);
  const double S0 = 0.1, Gs = 2.0, Gl = 0.7;
  const double dt = p.period() / 97.3;
  // 3 cycles cut from a longer run, as a caller would select them.
  const Series run = make_series(p, dt, 500, 1.7, [&](double th) {
    return S0 + Gs * (p.gamma0() * (1.0 - std::cos(th)) - p.gamma0()) +
           Gl / p.omega() * p.gamma0() * p.omega() * std::sin(th);
  });
  const Series s = select_window(run, run.t[40], run.t[40] + 3 * p.period() - 0.5 * dt);
  const OscillatoryResult r = analyze_oscillatory(s);
  EXPECT_EQ(r.cycles, 3);
  EXPECT_NEAR(r.G_storage, Gs, 1e-10 * Gs);
  EXPECT_NEAR(r.G_loss, Gl, 1e-10 * Gl);
  EXPECT_NEAR(r.S0, S0, 1e-10);
  EXPECT_NEAR(r.G_abs, std::hypot(Gs, Gl), 1e-10);
  EXPECT_NEAR(r.tan_delta, Gl / Gs, 1e-10);
  EXPECT_NEAR(r.I3_I1, 0.0, 1e-10);
  // Linear response: every EHM measure collapses onto the first harmonic.
  EXPECT_NEAR(r.e[1], Gs, 1e-10);
  EXPECT_NEAR(r.v[1], Gl / p.omega(), 1e-9);
  EXPECT_NEAR(r.G_M, Gs, 1e-10);
  EXPECT_NEAR(r.G_L, Gs, 1e-10);
  EXPECT_NEAR(r.eta_M, Gl / p.omega(), 1e-9);
  EXPECT_NEAR(r.eta_L, Gl / p.omega(), 1e-9);
  EXPECT_LT(r.residual_rms, 1e-12);
}

// Only the first harmonic dissipates: W = int_0^2pi S dgamma = int a_1 sin th gamma0 sin th dth
// = pi gamma0 a_1 = pi gamma0^2 G''. The trapezoid rule on a smooth periodic integrand is exact
// to rounding, for a closed window (last sample = first + m T) and a half-open one (the closing
// segment supplies the missing last interval).
TEST(Oscillatory, SinusoidDissipatedEnergy) {
  const Protocol p = Protocol::oscillatory(0.2, 2.0);
  const double Gs = 1.3, Gl = 0.4;
  const auto S = [&](double th) { return p.gamma0() * (-Gs * std::cos(th) + Gl * std::sin(th)); };
  const double dt = p.period() / 64.0;
  for (std::size_t count : {2 * 64 + 1, 2 * 64}) {
    const OscillatoryResult r = analyze_oscillatory(make_series(p, dt, count, 0.0, S));
    EXPECT_EQ(r.cycles, 2);
    EXPECT_NEAR(r.energy_per_cycle, pi * p.gamma0() * p.gamma0() * Gl, 1e-12);
    // S_max = gamma0 |G*| is attained only between samples; 64 samples/cycle get within
    // 1 - cos(pi/64) ~ 1.2e-3.
    EXPECT_NEAR(r.S_max, p.gamma0() * std::hypot(Gs, Gl), 1.5e-3 * p.gamma0() * std::hypot(Gs, Gl));
  }
}

// Known 1st, 3rd and 5th harmonics: I_n = |c_n| exactly. The EHM measures are checked against
// their definitions evaluated on the analytic signal, not against the harmonic sums the code
// uses: sigma'(th) = [S(th) - S(pi - th)]/2, sigma''(th) = [S(th) - S(-th)]/2, and
//   G'_M = dsigma'/dgamma at th = pi/2 (gamma - gamma0 = 0, dgamma/dth = gamma0),
//   G'_L = sigma'(pi) / gamma0 (strain deviation +gamma0 at th = pi),
//   eta'_M = dsigma''/dgamma_dot at th = 0 (dgamma_dot/dth = gamma0 w),
//   eta'_L = sigma''(pi/2) / (gamma0 w),
// by central differences (step 1e-5: error ~1e-10 relative, tolerance 1e-7).
TEST(Oscillatory, ThirdHarmonicRatiosAndEwoldtMeasures) {
  const Protocol p = Protocol::oscillatory(0.8, 0.05);
  const double a1 = 1.0, b1 = -2.0, a3 = 0.3, b3 = 0.25, a5 = -0.1, b5 = 0.05;
  const auto S = [&](double th) {
    return 0.4 + a1 * std::sin(th) + b1 * std::cos(th) + a3 * std::sin(3 * th) +
           b3 * std::cos(3 * th) + a5 * std::sin(5 * th) + b5 * std::cos(5 * th);
  };
  const OscillatoryResult r = analyze_oscillatory(make_series(p, p.period() / 50.5, 203, 0.3, S));
  EXPECT_NEAR(r.I3_I1, std::hypot(a3, b3) / std::hypot(a1, b1), 1e-12);
  EXPECT_NEAR(r.I5_I1, std::hypot(a5, b5) / std::hypot(a1, b1), 1e-12);
  EXPECT_NEAR(r.a[3], a3, 1e-12);
  EXPECT_NEAR(r.b[5], b5, 1e-12);
  // e_n = -b_n / gamma0 (header derivation), in particular e3 = -G'_3 in this phase.
  EXPECT_NEAR(r.e[3], -b3 / p.gamma0(), 1e-12);
  EXPECT_NEAR(r.e[3], -r.Gp[3], 1e-12);

  const auto elastic = [&](double th) { return 0.5 * (S(th) - S(pi - th)); };
  const auto viscous = [&](double th) { return 0.5 * (S(th) - S(-th)); };
  const double h = 1e-5, g0 = p.gamma0(), rate0 = p.gamma0() * p.omega();
  const double GM = (elastic(pi / 2 + h) - elastic(pi / 2 - h)) / (2 * h) / g0;
  const double GL = elastic(pi) / g0;
  const double etaM = (viscous(h) - viscous(-h)) / (2 * h) / rate0;
  const double etaL = viscous(pi / 2) / rate0;
  EXPECT_NEAR(r.G_M, GM, 1e-7 * std::abs(GM));
  EXPECT_NEAR(r.G_L, GL, 1e-7 * std::abs(GL));
  EXPECT_NEAR(r.eta_M, etaM, 1e-7 * std::abs(etaM));
  EXPECT_NEAR(r.eta_L, etaL, 1e-7 * std::abs(etaL));
}

// Perfectly plastic square loop S = S_y sgn(gamma_dot) = S_y sgn(sin th)
//   = (4 S_y / pi) sum_{odd n} sin(n th) / n,
// so a_n = 4 S_y / (pi n), b_n = 0, hence (header) e_n = 0 and
//   v_n = s_n a_n / (gamma0 w) = (-1)^((n-1)/2) 4 S_y / (pi n gamma0 w):
//   v1 = 4 S_y/(pi gamma0 w), v3 = -v1/3, v5 = v1/5; I3/I1 = 1/3, I5/I1 = 1/5.
// On N uniform samples per cycle (S = 0 at the jumps) the fit is the DFT, whose sine coefficient
// is (4/N) cot(n pi/N) = (4/(pi n)) (1 - (n pi/N)^2/3 + ...): relative error 2e-5 for n = 5,
// N = 2000; tolerance 1e-4. The b_n vanish by symmetry (1e-12).
// Energy: the loop traverses 4 gamma0 of strain at |S| = S_y, W = 4 gamma0 S_y. The integrand
// S gamma_dot = S_y gamma0 w |sin th| has kinks at the samples th = 0, pi, where the trapezoid
// rule with M = N/2 intervals per half cycle gives 2 (pi/(2M)) cot(pi/(2M)) instead of 2:
// relative error (pi/M)^2/12 ~ 8e-7; tolerance 1e-5.
// S_max = S_y, so the perfect-plastic ratio is 1.
TEST(Oscillatory, PerfectlyPlasticSquareLoop) {
  const Protocol p = Protocol::oscillatory(1.0, 0.01);
  const double Sy = 0.7;
  const std::size_t N = 2000, cycles = 2;
  Series s = sample_protocol(p, p.period() / N, cycles * N + 1);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::size_t k = i % N;  // sign from the sample index: sin(pi) rounds to +1e-16
    s.S[i] = (k == 0 || k == N / 2) ? 0.0 : (k < N / 2 ? Sy : -Sy);
  }
  const OscillatoryResult r = analyze_oscillatory(s);
  const double v1 = 4.0 * Sy / (pi * p.gamma0() * p.omega());
  EXPECT_NEAR(r.v[1], v1, 1e-4 * v1);
  EXPECT_NEAR(r.v[3], -v1 / 3.0, 1e-4 * v1 / 3.0);
  EXPECT_NEAR(r.v[5], v1 / 5.0, 1e-4 * v1 / 5.0);
  for (int n : {1, 3, 5, 7, 9}) EXPECT_NEAR(r.e[static_cast<std::size_t>(n)], 0.0, 1e-12);
  EXPECT_NEAR(r.I3_I1, 1.0 / 3.0, 1e-4);
  EXPECT_NEAR(r.I5_I1, 1.0 / 5.0, 1e-4);
  EXPECT_NEAR(r.G_storage, 0.0, 1e-12);
  EXPECT_NEAR(r.energy_per_cycle, 4.0 * p.gamma0() * Sy, 1e-5 * 4.0 * p.gamma0() * Sy);
  EXPECT_NEAR(r.S_max, Sy, 1e-12);
  EXPECT_NEAR(r.plastic_ratio, 1.0, 1e-5);
}

TEST(Oscillatory, RejectsBadInput) {
  const Protocol p = Protocol::oscillatory(1.0, 1.0);
  EXPECT_THROW(analyze_oscillatory(sample_protocol(p, p.period() / 10, 15)), std::invalid_argument);
  EXPECT_THROW(analyze_oscillatory(sample_protocol(p, p.period() / 100, 40)),
               std::invalid_argument);  // less than a cycle
  EXPECT_THROW(analyze_oscillatory(sample_protocol(Protocol{}, 0.1, 100)), std::invalid_argument);
}

}  // namespace
}  // namespace granrheo::analysis
