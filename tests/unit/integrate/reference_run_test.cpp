// The engine's stress series against a plain reference integrator (OpenMM's idea of a reference
// platform, here for a whole run): the same scheme as SllodLeapfrog (integrate/sllod_leapfrog.hpp:
// predictor, one correction, SLLOD term, kick, drift with the midpoint y), written as one loop
// per stage over the O(N^2) reference kernel (integrate/reference_forces.hpp), with no neighbor
// list, no reordering of the grains, no wrapping and no fused loops. Both start from the same
// jammed packing and are sheared with gamma(t) = gamma0 (1 - cos omega t); the shear stress
// S = S_el + S_dis + S_kin and the pressure of every step (paper eq. 7, observe/stress.hpp) must
// agree to round-off. A wrong correction, SLLOD term, kick, image shift or a pair missing from
// the list changes S by far more than the tolerance (one pair's term is ~1e-3 of S here).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <vector>

#include "../../physics/support.hpp"
#include "integrate/reference_forces.hpp"
#include "observe/stress.hpp"
#include "protocol/oscillatory_strain.hpp"
#include "protocol/preparation.hpp"
#include "protocol/simulation.hpp"

namespace granrheo {
namespace {

template <int D>
LeesEdwards<D> oscillating(const Box<D>& box, const protocol::OscillatoryStrain& strain) {
  return LeesEdwards<D>(
      box, [strain](double t) { return strain.strain(t); },
      [strain](double t) { return strain.strain_rate(t); });
}

// One step of sllod_leapfrog.hpp's scheme (with one correction), stage by stage.
template <int D>
StressSample reference_step(Particles<D>& grains, LeesEdwards<D>& boundary, Step n, double dt,
                            const contact::SpringDashpot& law) {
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
  GrainObservables observables;
  observables.resize(count);
  for (int pass = 0; pass < 2; ++pass) {
    for (int d = 0; d < D; ++d) {
      for (std::size_t i = 0; i < count; ++i) {
        predicted[d][i] = grains.velocity[d][i] + 0.5 * dt * grains.acceleration[d][i];
      }
    }
    for (int d = 0; d < D; ++d)
      std::fill(grains.acceleration[d].begin(), grains.acceleration[d].end(), 0.0);
    reference_contact_forces<D>(grains, predicted_view, boundary, rate, law, acceleration,
                                pass == 1 ? &observables : nullptr);
    for (std::size_t i = 0; i < count; ++i) grains.acceleration[0][i] -= rate * predicted[1][i];
  }
  for (std::size_t i = 0; i < count; ++i) {
    std::array<double, D> v;
    double squared = 0.0;
    for (int d = 0; d < D; ++d) {
      v[d] = grains.velocity[d][i] + 0.5 * dt * grains.acceleration[d][i];
      squared += v[d] * v[d];
    }
    observables.kinetic_xy[i] = grains.mass * v[0] * v[1];
    observables.kinetic_trace[i] = grains.mass * squared;
  }
  const StressSample sample = reduce_stress<D>(observables, boundary.box().volume());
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
void expect_stress_series_matches_reference(std::int64_t grains, double phi, Step steps,
                                            double tolerance) {
  auto spec = testing::paper_mix(grains, phi, 3);
  spec.fire.force_tolerance = 1e-8;
  spec.fire.max_iterations = 100000;
  const protocol::Packing<D> packing = protocol::prepare_packing<D>(spec);
  ASSERT_TRUE(packing.relaxation.converged);
  const protocol::OscillatoryStrain strain{1.0, 0.05};  // strain rate up to 0.05
  const auto law = contact::spring_dashpot(1.0, 1.0);
  const double dt = 0.2;
  protocol::Simulation<D> engine(packing.particles, oscillating<D>(packing.box, strain), law, dt,
                                 0.3);
  // The engine's constructor wrapped and sorted the grains; the reference starts from that.
  Particles<D> reference_grains = engine.particles;
  LeesEdwards<D> reference_boundary = oscillating<D>(packing.box, strain);
  double worst = 0.0, scale = 0.0;
  std::vector<double> engine_series, reference_series;
  for (Step n = 0; n < steps; ++n) {
    const StressSample fast = engine.step_observed(n);
    const StressSample slow = reference_step<D>(reference_grains, reference_boundary, n, dt, law);
    engine_series.push_back(fast.shear_stress);
    reference_series.push_back(slow.shear_stress);
    scale = std::max({scale, std::abs(slow.shear_stress), std::abs(slow.pressure)});
    worst = std::max({worst, std::abs(fast.shear_stress - slow.shear_stress),
                      std::abs(fast.pressure - slow.pressure)});
  }
  std::cout << "[reference-run] D=" << D << " N=" << grains << " steps=" << steps
            << " builds=" << engine.list.builds() << " max|S|,P=" << scale
            << " worst_difference=" << worst << " relative=" << worst / scale << "\n";
  EXPECT_GT(engine.list.builds(), 2);  // the run crossed rebuilds (reordering, wrapping)
  EXPECT_GT(scale, 1e-4);              // a stressed packing, not an empty box
  EXPECT_LT(worst, tolerance * scale);
}

// Tolerance: both paths sum the same terms in other orders (list vs index order, per-grain
// shares reduced in another grain order after the engine's reordering), ~1e-16 relative per
// step, which the dynamics then amplify. Observed over these 150 steps (13-15 rebuilds): about
// 9e-15 of max(|S|, P) in 2D and 6e-15 in 3D (the printed `relative`); 1e-11 leaves a factor
// of 1000 for other machines and compilers. Dropping the SLLOD term from the reference (tried)
// gives 4e-2.
TEST(SllodLeapfrog, StressSeriesMatchesReferenceIntegrator2D) {
  expect_stress_series_matches_reference<2>(200, 0.86, 150, 1e-11);
}
TEST(SllodLeapfrog, StressSeriesMatchesReferenceIntegrator3D) {
  expect_stress_series_matches_reference<3>(200, 0.70, 150, 1e-11);
}

}  // namespace
}  // namespace granrheo
