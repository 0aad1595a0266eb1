// The frictional laws' stability check (integrate/frictional_stability.hpp) on one pair of
// grains, against the scalar step map (integrate/stability.hpp) and the leapfrog limit of the
// tangential mode derived by hand.
#include "integrate/frictional_stability.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace granrheo {
namespace {

constexpr double kMass = 1.0;
constexpr double kRadius = 0.5;
constexpr double kOverlap = 0.01;

// Two grains of radius kRadius overlapping by kOverlap across `normal`.
template <int D>
LinearisedFrictionalStep<D> pair(const std::array<double, D>& normal) {
  const double inertia = Particles<D>::kInertiaFactor * kMass * kRadius * kRadius;
  LinearisedContact<D> contact;
  contact.i = 0;
  contact.j = 1;
  contact.normal = normal;
  contact.arms = friction::lever_arms(kRadius, kRadius, kOverlap);
  return LinearisedFrictionalStep<D>(kMass, {inertia, inertia}, {contact});
}

template <int D>
std::array<double, D> tilted_normal() {
  if constexpr (D == 2) {
    return {0.6, 0.8};
  } else {
    return {2.0 / 7.0, 3.0 / 7.0, 6.0 / 7.0};
  }
}

// Without a tangential law the pair is one normal mode: the relative coordinate has eigenvalue
// lambda = 2 / m, so (omega dt)^2 = 2 k dt^2 / m and c dt = 2 eta dt / m; the relaxation of each
// grain is theta = m / (m + dt eta) (its damping sum is eta). The other modes are free (radius
// 1, growing linearly). The check's growth is the scalar map's spectral radius where that
// exceeds 1, and at most kFrictionalAmplified where it does not.
template <int D>
void normal_mode_matches_the_scalar_map() {
  const auto linearised = pair<D>(tilted_normal<D>());
  struct Case {
    double dt, k, eta;
    int corrections;
  };
  for (const Case& c : {Case{1.6, 1.0, 0.0, 0}, Case{1.6, 1.0, 0.0, 1}, Case{1.2, 1.0, 1.0, 0},
                        Case{0.2, 1.0, 20.0, 1}, Case{0.2, 1.0, 20.0, 2}, Case{0.5, 1.0, 2.0, 3}}) {
    const FrictionalScheme scheme{c.dt, {c.k, c.eta}, {0.0, 0.0}, c.corrections};
    const double theta = kMass / (kMass + c.dt * c.eta);
    const double radius = step_map_spectral_radius(
        2.0 * c.k * c.dt * c.dt / kMass, 2.0 * c.eta * c.dt / kMass, c.corrections, theta);
    const double growth = linearised.growth_per_step(scheme, kFrictionalCheckSteps);
    if (radius > 1.0 + 1e-2) {
      // An amplified mode dominates after a few hundred steps: the mean over the last quarter is
      // its radius (a complex pair's norm wobbles by O(1/steps) about it).
      EXPECT_NEAR(growth / radius, 1.0, 1e-3) << c.dt << " " << c.eta << " " << c.corrections;
    } else {
      EXPECT_LE(growth, kFrictionalAmplified) << c.dt << " " << c.eta << " " << c.corrections;
    }
  }
  // The cases above cover both outcomes.
  EXPECT_GT(step_map_spectral_radius(2.0 * 1.6 * 1.6, 0.0, 0), 1.01);
  EXPECT_LT(step_map_spectral_radius(0.0, 2.0 * 20.0 * 0.2, 1, 1.0 / (1.0 + 0.2 * 20.0)),
            1.0 + 1e-12);
}

TEST(FrictionalStability, NormalModeMatchesTheScalarMap2D) {
  normal_mode_matches_the_scalar_map<2>();
}
TEST(FrictionalStability, NormalModeMatchesTheScalarMap3D) {
  normal_mode_matches_the_scalar_map<3>();
}

// The tangential mode of the pair, undamped: the tangential displacement of the contact points
// u_t = x_t,i - x_t,j - (a_i q_i + a_j q_j) x n has the inverse mass
//   2 / m + a_i^2 / I_i + a_j^2 / I_j = 2 / m + 2 a^2 / (f m R^2)
// (a = R - delta/2, I = f m R^2 with f = 1/2 for disks, 2/5 for spheres): a tangential spring kt
// makes it an oscillator with omega_t^2 = kt (2 + 2 a^2 / (f R^2)) / m, and leapfrog keeps it
// bounded only for omega_t dt < 2. With the normal spring 100 times softer, its mode is far below
// its own limit.
template <int D>
void tangential_mode_has_the_leapfrog_limit() {
  const auto linearised = pair<D>(tilted_normal<D>());
  const double kt = 1.0;
  const double a = kRadius - 0.5 * kOverlap;
  const double f = Particles<D>::kInertiaFactor;
  const double omega = std::sqrt(kt * (2.0 + 2.0 * a * a / (f * kRadius * kRadius)) / kMass);
  const double limit = 2.0 / omega;
  for (const int corrections : {0, 1, 2}) {
    const FrictionalScheme below{0.99 * limit, {0.01, 0.0}, {kt, 0.0}, corrections};
    const FrictionalScheme above{1.01 * limit, {0.01, 0.0}, {kt, 0.0}, corrections};
    EXPECT_LE(linearised.growth_per_step(below, kFrictionalCheckSteps), kFrictionalAmplified);
    // Beyond the limit: z^2 - (2 - s) z + 1 = 0 with s = (omega_t dt)^2 = 4 (1.01)^2 has the
    // real root of modulus (s - 2)/2 + sqrt(((s - 2)/2)^2 - 1).
    const double s = 4.0 * 1.01 * 1.01;
    const double root = 0.5 * (s - 2.0) + std::sqrt(0.25 * (s - 2.0) * (s - 2.0) - 1.0);
    EXPECT_NEAR(linearised.growth_per_step(above, kFrictionalCheckSteps), root, 1e-6 * root);
  }
}

TEST(FrictionalStability, TangentialModeHasTheLeapfrogLimit2D) {
  tangential_mode_has_the_leapfrog_limit<2>();
}
TEST(FrictionalStability, TangentialModeHasTheLeapfrogLimit3D) {
  tangential_mode_has_the_leapfrog_limit<3>();
}

// The state argument continues an iteration: 2000 steps and then 2000 more from where they left
// end where 4000 steps from the start end (the same bits).
TEST(FrictionalStability, StateContinuesTheIteration) {
  const auto linearised = pair<3>(tilted_normal<3>());
  // Lightly damped, so that the modes with energy outlive the 4000 steps.
  const FrictionalScheme scheme{0.05, {1.0, 0.01}, {2.0 / 7.0, 0.005}, 1};
  std::vector<double> state;
  linearised.growth_per_step(scheme, 2000, &state);
  const double continued = linearised.growth_per_step(scheme, 2000, &state);
  std::vector<double> whole;
  linearised.growth_per_step(scheme, 4000, &whole);
  EXPECT_EQ(state, whole);
  EXPECT_GT(continued, 0.99);
  EXPECT_LE(continued, kFrictionalAmplified);
}

}  // namespace
}  // namespace granrheo
