// Energy conservation without damping and without shear.
//
// With eta = 0 and gamma_dot = 0 the force does not depend on velocity, and the integrator
// (integrate/sllod_leapfrog.hpp) is the leapfrog / velocity Verlet scheme, for any number of
// velocity corrections. Velocity Verlet is symplectic: by backward error analysis it conserves
// a modified energy H~ = H + O(dt^2) exactly up to exponentially small terms, so the true energy
// E = U + K (K from the full-step velocity v_n = v_{n-1/2} + dt/2 a_n, as step_observed
// reports it) oscillates about a constant and does not drift.
//
// Size of the oscillation. A packing at an energy minimum, given random velocities, vibrates
// about its minimum with vibrational energy E_vib = K(0). For a harmonic mode of frequency
// omega, velocity Verlet conserves exactly K + U (1 - (omega dt)^2 / 4), so E differs from
// that constant by at most (omega dt)^2 / 4 * E_vib, and |E(t) - E(0)| <= (omega dt)^2 / 2 * E_vib.
// The fastest mode of the contact network is bounded by Gershgorin's theorem: each contact adds
// a Hessian block of norm k (its transverse part, -f / r, is smaller), so
// omega_max^2 <= 2 k Z_max / m with Z_max the largest contact number of a grain.
// The bound is for the harmonic (small amplitude) limit; rattlers, which bounce in their cages
// and open and close contacts (a kink in the force), are where it could fail, so the velocities
// are kept small (amplitude ~ v / omega, a few 1e-3, below the typical overlap ~ 2e-2 at
// phi = 0.70) and the test demands
//   max |E(t) - E(0)| <= (omega_max dt)^2 / 2 * K(0)
// (a factor 2 above the harmonic estimate (omega_max dt)^2 / 4 * K(0)), and, for the drift,
//   |slope of a linear fit of E(t)| * duration <= 5e-2 of the same bound
// over 1e5 steps (fitting a line to a bounded oscillation gives a small fraction of its
// amplitude; a secular drift grows with the duration and would exceed it).
// Also |E(t) - E(0)| / E(0) < 1e-3 (E(0) is mostly the elastic energy of the jammed packing).
// The oscillation is second order: halving dt divides it by 4 (checked within [3, 5]).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <vector>

#include "protocol/preparation.hpp"
#include "protocol/simulation.hpp"
#include "support.hpp"

namespace granrheo {
namespace {

struct EnergyTrace {
  double initial_kinetic = 0.0;
  double initial_energy = 0.0;
  double max_deviation = 0.0;  // max |E(t) - E(0)|
  double drift = 0.0;          // slope of a least-squares line through E(t), times the duration
  double omega_max_squared = 0.0;
};

// A relaxed, jammed 3D packing (phi = 0.70, above phi_J ~ 0.645), shared by the tests.
const protocol::Packing<3>& jammed_packing() {
  static const protocol::Packing<3> packing =
      protocol::prepare_packing<3>(testing::paper_mix(256, 0.70, 3));
  return packing;
}

// The harmonic bound (omega_max dt)^2 / 2 * K(0) on |E(t) - E(0)|.
double bound(const EnergyTrace& trace, double dt) {
  return 0.5 * trace.omega_max_squared * dt * dt * trace.initial_kinetic;
}

EnergyTrace trace_energy(double dt, double duration, int samples) {
  const auto& packing = jammed_packing();
  Particles<3> particles = packing.particles;
  testing::randomize_velocities(particles, 1e-2, 11);
  // Zero total momentum, so that the packing does not drift through the box.
  const Vec<3> momentum = testing::total_momentum(particles);
  for (int d = 0; d < 3; ++d) {
    for (double& v : particles.velocity[d]) v -= momentum[d] / particles.mass / particles.size();
  }
  protocol::Simulation<3> simulation(std::move(particles), LeesEdwards<3>::periodic(packing.box),
                                     contact::spring_dashpot(1.0, 0.0), dt, 0.3, 0);
  const Step steps = static_cast<Step>(std::llround(duration / dt));
  const Step every = steps / samples;
  std::vector<double> times, energies;
  EnergyTrace trace;
  for (Step n = 0; n < steps; ++n) {
    if (n % every != 0) {
      simulation.step(n);
      continue;
    }
    const StressSample sample = simulation.step_observed(n);
    const double energy = sample.elastic_energy + sample.kinetic_energy;
    if (n == 0) {
      trace.initial_kinetic = sample.kinetic_energy;
      trace.initial_energy = energy;
      // The largest number of contacts of one grain, both sides of every pair counted.
      std::vector<std::uint32_t> contacts(simulation.particles.size(), 0);
      simulation.contacts().for_each_row(
          contacts.size(),
          [&](std::size_t i, const std::uint32_t* first, const std::uint32_t* last) {
            contacts[i] += static_cast<std::uint32_t>(last - first);
            for (const std::uint32_t* j = first; j != last; ++j) ++contacts[*j];
          });
      const double z_max = *std::max_element(contacts.begin(), contacts.end());
      trace.omega_max_squared = 2.0 * 1.0 * z_max / simulation.particles.mass;
    }
    trace.max_deviation = std::max(trace.max_deviation, std::abs(energy - trace.initial_energy));
    times.push_back(time_at(n, dt));
    energies.push_back(energy);
  }
  double mean_t = 0.0, mean_e = 0.0;
  for (std::size_t s = 0; s < times.size(); ++s) {
    mean_t += times[s] / times.size();
    mean_e += energies[s] / times.size();
  }
  double covariance = 0.0, variance = 0.0;
  for (std::size_t s = 0; s < times.size(); ++s) {
    covariance += (times[s] - mean_t) * (energies[s] - mean_e);
    variance += (times[s] - mean_t) * (times[s] - mean_t);
  }
  trace.drift = covariance / variance * duration;
  std::cout << "[energy] dt=" << dt << " steps=" << steps << " E0=" << trace.initial_energy
            << " K0=" << trace.initial_kinetic << " max|dE|=" << trace.max_deviation
            << " max|dE|/E0=" << trace.max_deviation / trace.initial_energy
            << " drift=" << trace.drift << " bound=" << bound(trace, dt) << "\n";
  return trace;
}

TEST(Energy, VelocityVerletBoundedWithoutDrift) {
  const double dt = 0.01;
  ASSERT_TRUE(jammed_packing().relaxation.converged);
  const EnergyTrace trace = trace_energy(dt, 1000.0, 1000);  // 1e5 steps
  ASSERT_GT(trace.initial_kinetic, 0.0);
  EXPECT_LE(trace.max_deviation, bound(trace, dt));
  EXPECT_LE(std::abs(trace.drift), 5e-2 * bound(trace, dt));
  // The relative fluctuation of the total energy (dominated by the jammed elastic energy).
  EXPECT_LT(trace.max_deviation / trace.initial_energy, 1e-3);
}

TEST(Energy, FluctuationIsSecondOrderInTimeStep) {
  const EnergyTrace fine = trace_energy(0.01, 200.0, 2000);
  const EnergyTrace coarse = trace_energy(0.02, 200.0, 2000);
  const double ratio = coarse.max_deviation / fine.max_deviation;
  EXPECT_GT(ratio, 3.0);
  EXPECT_LT(ratio, 5.0);
}

}  // namespace
}  // namespace granrheo
