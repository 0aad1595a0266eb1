// The engine's stress series against a plain reference integrator (OpenMM's idea of a reference
// platform, here for a whole run): the same scheme as SllodLeapfrog
// (integrate/sllod_leapfrog.hpp: predictor, corrections, SLLOD term, kick, drift with the
// midpoint y), written as one loop per stage over the O(N^2) reference kernel
// (integrate/reference_forces.hpp), with no neighbor list, no reordering of the grains, no
// wrapping and no fused loops. Both start from the same jammed packing and are sheared with
// gamma(t) = gamma0 (1 - cos omega t). The shear stress S = S_el + S_dis + S_kin and the
// pressure of every step (paper eq. 7, observe/stress.hpp), the energies and the largest
// overlap must agree to round-off and the contact number exactly, for 0, 1 and 2 velocity
// corrections. A wrong correction, SLLOD term, kick, image shift or a pair missing from the
// list changes S by far more than the tolerance (one pair's term is ~1e-3 of S here).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <vector>

#include "../../physics/support.hpp"
#include "core/strain_protocol.hpp"
#include "integrate/reference_forces.hpp"
#include "observe/stress.hpp"
#include "protocol/preparation.hpp"
#include "protocol/simulation.hpp"

namespace granrheo {
namespace {

template <int D>
LeesEdwards<D> oscillating(const Box<D>& box, const StrainProtocol& strain) {
  return LeesEdwards<D>(
      box, [strain](double t) { return strain.strain(t); },
      [strain](double t) { return strain.strain_rate(t); });
}

// One step of sllod_leapfrog.hpp's scheme with `corrections` fixed-point updates, stage by
// stage.
template <int D>
StressSample reference_step(Particles<D>& grains, LeesEdwards<D>& boundary, Step n, double dt,
                            const contact::SpringDashpot& law, int corrections) {
  const std::size_t count = grains.size();
  boundary.set_time(time_at(n, dt));
  const double rate = boundary.strain_rate();
  std::array<std::vector<double>, D> predicted;
  ConstArrays<D> predicted_view;
  MutableArrays<D> acceleration;
  for (int d = 0; d < D; ++d) {
    predicted[d].resize(count);
    predicted_view[d] = predicted[d].data();
    acceleration[d] = grains.acceleration[d].data();
  }
  StepObservables observables;
  for (int pass = 0; pass <= corrections; ++pass) {
    for (int d = 0; d < D; ++d) {
      for (std::size_t i = 0; i < count; ++i) {
        predicted[d][i] = grains.velocity[d][i] + 0.5 * dt * grains.acceleration[d][i];
      }
    }
    for (int d = 0; d < D; ++d)
      std::fill(grains.acceleration[d].begin(), grains.acceleration[d].end(), 0.0);
    reference_contact_forces<D>(grains, predicted_view, boundary, rate, law, acceleration,
                                pass == corrections ? &observables : nullptr);
    for (std::size_t i = 0; i < count; ++i) grains.acceleration[0][i] -= rate * predicted[1][i];
  }
  KineticSums kinetic;
  for (std::size_t i = 0; i < count; ++i) {
    std::array<double, D> v;
    double squared = 0.0;
    for (int d = 0; d < D; ++d) {
      v[d] = grains.velocity[d][i] + 0.5 * dt * grains.acceleration[d][i];
      squared += v[d] * v[d];
    }
    kinetic.xy += grains.mass * v[0] * v[1];
    kinetic.trace += grains.mass * squared;
  }
  observables.kinetic_parts.assign(1, kinetic);
  const StressSample sample = reduce_stress<D>(observables, count, boundary.box().volume());
  const double strain_increment = boundary.strain_at(time_at(n + 1, dt)) - boundary.strain();
  for (std::size_t i = 0; i < count; ++i) {
    for (int d = 0; d < D; ++d) grains.velocity[d][i] += dt * grains.acceleration[d][i];
    const double y_mid = grains.position[1][i] + 0.5 * dt * grains.velocity[1][i];
    for (int d = 0; d < D; ++d) grains.position[d][i] += dt * grains.velocity[d][i];
    grains.position[0][i] += strain_increment * y_mid;
  }
  return sample;
}

template <int D>
void expect_stress_series_matches_reference(std::int64_t grains, double phi, int corrections,
                                            Step steps, double tolerance) {
  auto spec = testing::paper_mix(grains, phi, 3);
  spec.fire.force_tolerance = 1e-8;
  spec.fire.max_iterations = 100000;
  const protocol::Packing<D> packing = protocol::prepare_packing<D>(spec);
  ASSERT_TRUE(packing.relaxation.converged);
  const StrainProtocol strain = StrainProtocol::oscillatory(1.0, 0.05);  // strain rate up to 0.05
  const auto law = contact::spring_dashpot(1.0, 1.0);
  const double dt = 0.2;
  protocol::Simulation<D> engine(packing.particles, oscillating<D>(packing.box, strain), law, dt,
                                 0.3, corrections);
  // The engine's constructor wrapped and sorted the grains; the reference starts from that.
  Particles<D> reference_grains = engine.particles;
  LeesEdwards<D> reference_boundary = oscillating<D>(packing.box, strain);
  // Every step is observed, so a part of the sums left over from an earlier step (a task or
  // block not written again) would show as a wrong S, P or contact number.
  double worst = 0.0, scale = 0.0, worst_energy = 0.0, energy_scale = 0.0;
  std::int64_t contact_number_mismatches = 0;
  for (Step n = 0; n < steps; ++n) {
    const StressSample fast = engine.step_observed(n);
    const StressSample slow =
        reference_step<D>(reference_grains, reference_boundary, n, dt, law, corrections);
    scale = std::max({scale, std::abs(slow.shear_stress), std::abs(slow.pressure)});
    worst = std::max({worst, std::abs(fast.shear_stress - slow.shear_stress),
                      std::abs(fast.pressure - slow.pressure)});
    energy_scale = std::max({energy_scale, slow.elastic_energy, slow.max_overlap_ratio});
    worst_energy = std::max({worst_energy, std::abs(fast.elastic_energy - slow.elastic_energy),
                             std::abs(fast.kinetic_energy - slow.kinetic_energy),
                             std::abs(fast.max_overlap_ratio - slow.max_overlap_ratio)});
    if (fast.contact_number != slow.contact_number) ++contact_number_mismatches;
  }
  std::cout << "[reference-run] D=" << D << " N=" << grains << " corrections=" << corrections
            << " steps=" << steps << " builds=" << engine.list.builds() << " max|S|,P=" << scale
            << " relative=" << worst / scale << " energies_relative=" << worst_energy / energy_scale
            << "\n";
  EXPECT_GE(engine.list.builds(), 2);  // the run crossed rebuilds (reordering, wrapping)
  EXPECT_GT(scale, 1e-4);              // a stressed packing, not an empty box
  EXPECT_LT(worst, tolerance * scale);
  EXPECT_LT(worst_energy, tolerance * energy_scale);
  EXPECT_EQ(contact_number_mismatches, 0);
}

// Tolerance: both paths sum the same terms in other orders (list vs index order, sums per task
// and per block of grains after the engine's reordering), ~1e-16 relative per
// step, which the dynamics then amplify. Observed over 150 steps (13-15 rebuilds): at most
// 4e-14 of max(|S|, P) and 3e-14 of the energy scale (the printed `relative`; 2D with 0, 1, 2
// corrections, 3D with 1 and 2); 1e-11 leaves a factor of 300 for other machines and compilers.
// With the predictor alone the 3D run is more chaotic: the difference grows smoothly by about
// 10x every 10 steps (1e-18 at step 10, 4e-14 at step 50, 2e-7 at step 140, the contact
// numbers equal throughout), so that case runs 40 steps (2 rebuilds; observed 1.2e-12) with a
// tolerance of 1e-10. Dropping the SLLOD term from the reference (tried) gives 4e-2.
TEST(SllodLeapfrog, StressSeriesMatchesReferenceIntegrator2D) {
  for (int corrections : {0, 1, 2}) {
    expect_stress_series_matches_reference<2>(200, 0.86, corrections, 150, 1e-11);
  }
}
TEST(SllodLeapfrog, StressSeriesMatchesReferenceIntegrator3D) {
  expect_stress_series_matches_reference<3>(200, 0.70, 0, 40, 1e-10);
  for (int corrections : {1, 2}) {
    expect_stress_series_matches_reference<3>(200, 0.70, corrections, 150, 1e-11);
  }
}

}  // namespace
}  // namespace granrheo
