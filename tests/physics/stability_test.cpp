// The integrator's stability limit (integrate/stability.hpp) against the integrator itself.
//
// A ring of 8 equal grains (m = 1, diameter 1) along x, spaced 0.95 in a periodic box of length
// 7.6, each pressed by its two neighbours: L = L_C8 (x) e_x e_x^T, whose largest eigenvalue is
// that of the cycle C8, 2 - 2 cos(pi) = 4, with the alternating displacement (+1, -1, ...) as
// its mode. Grains at the same y and z feel forces along x only, so that mode evolves alone
// and, while every contact stays closed, linearly: its amplitude must grow or decay per step by
// the spectral radius of the scheme's step map for lambda = 4, and the check must bracket
// lambda = 4 and give the verdict the run shows. With the Hertzian law (contact/hertz_spring.hpp)
// each contact weighs w = sqrt(R* delta) = sqrt(0.25 * 0.05) in L (ModeScale), so the ring's
// eigenvalue is 4 w, with stiffness scale (3/2) k and damping scale eta: the same step map at
// omega^2 = (3/2) k 4 w / m and c = eta 4 w / m. (The linear ring's bound max (Z_i + Z_j) = 4
// is exact in integers; the Hertzian one's is 4 w to its rounding.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "protocol/run_driver.hpp"
#include "protocol/simulation.hpp"
#include "support.hpp"

namespace granrheo {
namespace {

constexpr int kChainGrains = 8;
constexpr double kSpacing = 0.95;
constexpr double kLambda = 4.0;

struct RingResult {
  double growth_per_step = 0.0;  // measured
  StabilityCheck check;
};

RingResult shear_free_ring(double dt, int corrections, const contact::AnyLaw& law) {
  std::vector<Vec<3>> positions;
  for (int k = 0; k < kChainGrains; ++k) positions.push_back({kSpacing * (k + 0.5), 2.0, 2.0});
  auto particles = testing::grains_at<3>(positions, std::vector<double>(kChainGrains, 0.5));
  // The alternating mode, 1e-6: at 3% from the limit it grows by at most ~1e4 in 200 steps, far
  // from opening a contact (overlap 0.05), or decays to ~1e-10, far above the positions'
  // round-off (~1e-15).
  for (std::size_t i = 0; i < particles.size(); ++i) {
    particles.velocity[0][i] = (particles.id[i] % 2 == 0 ? 1e-6 : -1e-6);
  }
  Box<3> box;
  box.length = {kChainGrains * kSpacing, 4.0, 4.0};
  protocol::Simulation<3> simulation(std::move(particles), LeesEdwards<3>::periodic(box), law, dt,
                                     0.3, corrections);
  protocol::ShearRun run;
  run.law = law;
  run.dt = dt;
  run.velocity_corrections = corrections;
  RingResult result;
  result.check = protocol::check_stability(simulation, run, 0);

  std::vector<double> start(kChainGrains);
  for (std::size_t i = 0; i < kChainGrains; ++i) {
    start[simulation.particles.id[i]] = simulation.particles.position[0][i];
  }
  // Largest |mode amplitude| over two windows of 50 steps, 100 steps apart: with an oscillating
  // pair of eigenvalues both maxima catch a crest.
  double early = 0.0, late = 0.0;
  for (Step n = 0; n < 200; ++n) {
    simulation.step(n);
    const Particles<3>& p = simulation.particles;
    double amplitude = 0.0;
    for (std::size_t i = 0; i < kChainGrains; ++i) {
      const double sign = p.id[i] % 2 == 0 ? 1.0 : -1.0;
      amplitude += sign * (p.position[0][i] - start[p.id[i]]) / kChainGrains;
    }
    if (n >= 50 && n < 100) early = std::max(early, std::abs(amplitude));
    if (n >= 150) late = std::max(late, std::abs(amplitude));
  }
  result.growth_per_step = std::exp(std::log(late / early) / 100.0);
  return result;
}

// `weight`: each contact's w; `stiffness`, `damping`: the law's ModeScale.
void expect_ring_follows_the_step_map(
    int corrections, const contact::AnyLaw& law = contact::spring_dashpot(1.0, 1.0),
    double weight = 1.0, double stiffness = 1.0, double damping = 1.0) {
  const double lambda = kLambda * weight;
  const double dt_limit = largest_stable_dt(lambda, stiffness, damping, 1.0, corrections);
  for (const double fraction : {0.97, 1.03}) {
    const double dt = fraction * dt_limit;
    const RingResult ring = shear_free_ring(dt, corrections, law);
    const double predicted =
        step_map_spectral_radius(stiffness * lambda * dt * dt, damping * lambda * dt, corrections);
    std::cout << "[ring] corrections=" << corrections << " dt=" << dt << " (" << fraction << " of "
              << dt_limit << ") growth=" << ring.growth_per_step << " predicted=" << predicted
              << " lambda in [" << ring.check.spectrum.lower << ", " << ring.check.spectrum.upper
              << "] verdict=" << ring.check.verdict() << "\n";
    // The measured rate per step is that of the window maxima: within 0.1% of the radius (the
    // crests are sampled once per step).
    EXPECT_NEAR(ring.growth_per_step, predicted, 1e-3 * predicted);
    EXPECT_EQ(fraction < 1.0, ring.growth_per_step < 1.0);
    // The check sees the ring's one eigenvalue from both sides: C8's largest is 4, and so is
    // max (Z_i + Z_j) = 2 + 2. The power iteration stops at a change of 1e-6 per iteration,
    // which leaves 1e-6 / (1 - (3.41 / 4)^2) ~ 4e-6 relative (C8's next eigenvalue 2 + sqrt 2).
    EXPECT_NEAR(ring.check.spectrum.lower, lambda, 2e-5 * lambda);
    EXPECT_NEAR(ring.check.spectrum.upper, lambda, 1e-12 * lambda);  // w's rounding
    EXPECT_STREQ(ring.check.verdict(), fraction < 1.0 ? "stable" : "unstable");
  }
}

TEST(IntegratorStability, RingFollowsTheStepMapWithThePredictorAlone) {
  expect_ring_follows_the_step_map(0);
}

TEST(IntegratorStability, RingFollowsTheStepMapWithOneCorrection) {
  expect_ring_follows_the_step_map(1);
}

TEST(IntegratorStability, HertzianRingFollowsTheStepMapWithOneCorrection) {
  const double overlap = 1.0 - kSpacing;
  // eta = 4: the dashpot sets the limit, at omega dt ~ 0.8 as in the linear ring, where the
  // window maxima sample the crests as finely.
  expect_ring_follows_the_step_map(1, contact::hertz(1.0, 4.0), std::sqrt(0.25 * overlap), 1.5,
                                   4.0);
}

}  // namespace
}  // namespace granrheo
