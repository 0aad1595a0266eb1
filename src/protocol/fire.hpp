// FIRE energy minimisation (Bitzek, Koskinen, Gaehler, Moseler & Gumbsch, PRL 97, 170201
// (2006)), in the semi-implicit Euler form of Guenole et al., Comput. Mater. Sci. 175, 109584
// (2020), with the parameters recommended there.
//
// Minimises the elastic energy of the contact law at fixed box (no shear, dashpot inactive:
// the force loop runs at rest, ContactSet::find_and_apply_at_rest, and reads no velocities).
// Converged when every grain's net force is below `force_tolerance`. All global sums are
// deterministic_sum, so the relaxed packing has the same bits for any thread count.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/deterministic_sum.hpp"
#include "core/particles.hpp"
#include "integrate/contact_forces.hpp"
#include "neighbor/verlet_list.hpp"
#include "space/lees_edwards.hpp"

namespace granrheo::protocol {

struct FireOptions {
  double force_tolerance = 1e-10;
  std::int64_t max_iterations = 2000000;
  double dt_start = 0.02;
  double dt_max = 0.2;
  double dt_min = 1e-4;
  int delay_steps = 5;  // N_min: steps with P > 0 before dt may grow
  double dt_grow = 1.1;
  double dt_shrink = 0.5;
  double alpha_start = 0.1;
  double alpha_shrink = 0.99;
};

struct FireResult {
  std::int64_t iterations = 0;
  double max_force = 0.0;
  bool converged = false;
};

template <int D, class Law>
FireResult minimize_fire(Particles<D>& particles, const LeesEdwards<D>& boundary,
                         VerletList<D>& list, const Law& law, const FireOptions& options) {
  const std::size_t n = particles.size();
  for (int d = 0; d < D; ++d) {
    std::fill(particles.velocity[d].begin(), particles.velocity[d].end(), 0.0);
  }
  std::vector<double> blocks;
  ContactSet<D> contacts;
  list.build(particles, boundary);
  double dt = options.dt_start;
  double alpha = options.alpha_start;
  int steps_since_reset = 0;
  FireResult result;
  for (result.iterations = 0; result.iterations < options.max_iterations; ++result.iterations) {
    if (list.needs_rebuild()) list.build(particles, boundary);
    MutableArrays<D> force;
    for (int d = 0; d < D; ++d) force[d] = particles.acceleration[d].data();
    contacts.find_and_apply_at_rest(particles, list, law, force);

    auto& v = particles.velocity;
    auto& f = particles.acceleration;
    double max_force_squared = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      double squared = 0.0;
      for (int d = 0; d < D; ++d) squared += f[d][i] * f[d][i];
      max_force_squared = std::max(max_force_squared, squared);
    }
    result.max_force = std::sqrt(max_force_squared) * particles.mass;
    if (result.max_force < options.force_tolerance) {
      result.converged = true;
      break;
    }
    const double power = deterministic_sum(
        n,
        [&](std::size_t i) {
          double p = 0.0;
          for (int d = 0; d < D; ++d) p += f[d][i] * v[d][i];
          return p;
        },
        blocks);
    if (power > 0.0) {
      if (++steps_since_reset > options.delay_steps) {
        dt = std::min(dt * options.dt_grow, options.dt_max);
        alpha *= options.alpha_shrink;
      }
    } else {
      steps_since_reset = 0;
      dt = std::max(dt * options.dt_shrink, options.dt_min);
      alpha = options.alpha_start;
      // Guenole et al.: step back half a step, then restart from rest.
      auto& displacement = list.displacement_arrays();
      for (int d = 0; d < D; ++d) {
        for (std::size_t i = 0; i < n; ++i) {
          particles.position[d][i] -= 0.5 * dt * v[d][i];
          displacement[d][i] -= 0.5 * dt * v[d][i];
          v[d][i] = 0.0;
        }
      }
    }
    // Semi-implicit Euler kick, then mix the velocity towards the force direction.
    for (int d = 0; d < D; ++d) {
      for (std::size_t i = 0; i < n; ++i) v[d][i] += dt * f[d][i];
    }
    auto squared_norm = [&](const std::array<std::vector<double>, D>& field) {
      return deterministic_sum(
          n,
          [&](std::size_t i) {
            double s = 0.0;
            for (int d = 0; d < D; ++d) s += field[d][i] * field[d][i];
            return s;
          },
          blocks);
    };
    const double velocity_norm = std::sqrt(squared_norm(v));
    const double force_norm = std::sqrt(squared_norm(f));
    const double mix = force_norm > 0.0 ? alpha * velocity_norm / force_norm : 0.0;
    auto& displacement = list.displacement_arrays();
    double max_displacement_squared = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      double squared = 0.0;
      for (int d = 0; d < D; ++d) {
        v[d][i] = (1.0 - alpha) * v[d][i] + mix * f[d][i];
        particles.position[d][i] += dt * v[d][i];
        displacement[d][i] += dt * v[d][i];
        squared += displacement[d][i] * displacement[d][i];
      }
      max_displacement_squared = std::max(max_displacement_squared, squared);
    }
    list.set_max_displacement(std::sqrt(max_displacement_squared));
  }
  for (int d = 0; d < D; ++d) {
    std::fill(particles.velocity[d].begin(), particles.velocity[d].end(), 0.0);
    std::fill(particles.acceleration[d].begin(), particles.acceleration[d].end(), 0.0);
  }
  return result;
}

}  // namespace granrheo::protocol
