// Conservation of the total peculiar momentum P = sum_i m v_i.
//
// SLLOD (paper eqs. 3-4) gives dP/dt = sum_i sum_j f_ij - gamma_dot P_y e_x. The contact forces
// are pairwise antisymmetric (f_ji = -f_ij, also for the dashpot, whose relative velocity
// includes the streaming term gamma_dot r_ij,y e_x that is odd in r_ij), so their sum vanishes
// and
//   * at a fixed strain (gamma_dot = 0; periodic box or Lees-Edwards at any strain) P is
//     conserved: P(t) = P(0);
//   * at a constant rate gamma_dot, P_y is conserved and P_x(t) = P_x(0) - gamma_dot P_y(0) t.
//     The leapfrog kick adds dt sum_i a_i = -dt gamma_dot sum_i v*_y per step, and
//     sum_i v*_y = P_y / m since sum_i a_y = 0, so the discrete solution is exactly
//     P_x(n dt) = P_x(0) - n dt gamma_dot P_y(0).
// Both hold up to round-off: the engine sums each grain's forces separately, so sum_i F_i is
// zero only to ~1e-16 of the force sums; over 2000 steps of dt = 0.01 this accumulates far below
// the tolerance 1e-12 * sum_i m |v_i(0)| used here.
//
// The grains are placed at random (not relaxed) at phi = 0.65 with random velocities, and the
// dashpot is on (eta = 1), so the forces are large and dissipative and many contacts cross the
// periodic and the sheared boundaries.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>

#include "protocol/preparation.hpp"
#include "protocol/simulation.hpp"
#include "support.hpp"

namespace granrheo {
namespace {

constexpr double kDt = 0.01;
constexpr Step kSteps = 2000;

protocol::Packing<3> random_grains() {
  auto packing = protocol::random_packing<3>(testing::paper_mix(256, 0.65, 5));
  testing::randomize_velocities(packing.particles, 0.1, 17);
  // A nonzero mean momentum, also along y (it drives the SLLOD term).
  for (double& v : packing.particles.velocity[0]) v += 0.02;
  for (double& v : packing.particles.velocity[1]) v += 0.05;
  return packing;
}

double momentum_scale(const Particles<3>& particles) {
  double sum = 0.0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    sum += particles.mass * norm<3>(particles.velocity_of(i));
  }
  return sum;
}

// Contacts whose partner is a periodic image one period up or down in y (the sheared boundary).
std::size_t contacts_across_y(const protocol::Simulation<3>& simulation) {
  const auto& list = simulation.list;
  const auto& p = simulation.particles;
  std::size_t count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t entry = list.offsets()[i]; entry < list.offsets()[i + 1]; ++entry) {
      const int image_y = (list.images()[entry] / 3) % 3 - 1;
      const Vec<3> r = list.separation(p, i, entry);
      const double reach = p.radius[i] + p.radius[list.neighbors()[entry]];
      if (image_y != 0 && dot<3>(r, r) < reach * reach) ++count;
    }
  }
  return count;  // the half list holds each pair once
}

void expect_conserved(LeesEdwards<3>::StrainFunction strain,
                      LeesEdwards<3>::StrainFunction strain_rate, double rate) {
  auto packing = random_grains();
  const Vec<3> initial = testing::total_momentum(packing.particles);
  const double tolerance = 1e-12 * momentum_scale(packing.particles);
  LeesEdwards<3> boundary(packing.box, std::move(strain), std::move(strain_rate));
  protocol::Simulation<3> simulation(std::move(packing.particles), std::move(boundary),
                                     contact::spring_dashpot(1.0, 1.0), kDt, 0.3);
  const std::size_t across = contacts_across_y(simulation);
  EXPECT_GT(across, 10u);
  std::cout << "[momentum] contacts across the y boundary: " << across << "\n";
  for (Step n = 0; n < kSteps; ++n) simulation.step(n);
  const Vec<3> final_momentum = testing::total_momentum(simulation.particles);
  const double t = time_at(kSteps, kDt);
  EXPECT_NEAR(final_momentum[0], initial[0] - rate * initial[1] * t, tolerance);
  EXPECT_NEAR(final_momentum[1], initial[1], tolerance);
  EXPECT_NEAR(final_momentum[2], initial[2], tolerance);
  // The forces did act: the momentum exchanged between grains is many orders of magnitude
  // above the tolerance.
  const auto start = random_grains().particles;
  const auto& p = simulation.particles;
  double exchanged = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec<3> change = p.velocity_of(i);
    const Vec<3> before = start.velocity_of(p.id[i]);
    for (int d = 0; d < 3; ++d) change[d] -= before[d];
    exchanged += p.mass * norm<3>(change);
  }
  EXPECT_GT(exchanged, 1e9 * tolerance);
  std::cout << "[momentum] rate=" << rate << " dP=("
            << final_momentum[0] - (initial[0] - rate * initial[1] * t) << ", "
            << final_momentum[1] - initial[1] << ", " << final_momentum[2] - initial[2]
            << ") tolerance=" << tolerance << " exchanged=" << exchanged << "\n";
}

void expect_conserved_at_fixed_strain(double gamma) {
  expect_conserved([gamma](double) { return gamma; }, [](double) { return 0.0; }, 0.0);
}

TEST(Momentum, ConservedInPeriodicBox) { expect_conserved_at_fixed_strain(0.0); }

TEST(Momentum, ConservedAtFixedStrain03) { expect_conserved_at_fixed_strain(0.3); }

TEST(Momentum, ConservedAtFixedStrain07) { expect_conserved_at_fixed_strain(0.7); }

TEST(Momentum, ConservedAtFixedStrain19) { expect_conserved_at_fixed_strain(1.9); }

// Constant shear rate from gamma = 1.9: P_x follows the SLLOD term exactly.
TEST(Momentum, SllodTermAtConstantRate) {
  const double rate = 0.05;
  expect_conserved([rate](double t) { return 1.9 + rate * t; }, [rate](double) { return rate; },
                   rate);
}

}  // namespace
}  // namespace granrheo
