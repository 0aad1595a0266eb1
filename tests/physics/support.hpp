// Small builders shared by the physics tests.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "contact/normal_contact.hpp"
#include "core/box.hpp"
#include "core/particles.hpp"
#include "core/vec.hpp"
#include "integrate/contact_forces.hpp"
#include "neighbor/verlet_list.hpp"
#include "observe/contacts.hpp"
#include "observe/stress.hpp"
#include "protocol/preparation.hpp"
#include "space/lees_edwards.hpp"

namespace granrheo::testing {

template <int D>
Particles<D> grains_at(const std::vector<Vec<D>>& positions, const std::vector<double>& radii) {
  Particles<D> particles;
  particles.resize(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    for (int d = 0; d < D; ++d) particles.position[d][i] = positions[i][d];
    particles.radius[i] = radii[i];
  }
  return particles;
}

// A crystal's sites and its box: monodisperse lattices of nearest-neighbor distance r.
template <int D>
struct Crystal {
  std::vector<Vec<D>> sites;
  Box<D> box;
};

// fcc, `cells` cubic cells of side a = r sqrt(2) per edge, cube axes along x, y, z.
inline Crystal<3> fcc(int cells, double distance) {
  const double a = distance * std::sqrt(2.0);
  const std::vector<Vec<3>> basis = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  Crystal<3> crystal;
  crystal.box = Box<3>::cube(cells * a);
  for (int i = 0; i < cells; ++i) {
    for (int j = 0; j < cells; ++j) {
      for (int k = 0; k < cells; ++k) {
        for (const auto& b : basis) {
          crystal.sites.push_back({a * (i + b[0]), a * (j + b[1]), a * (k + b[2])});
        }
      }
    }
  }
  return crystal;
}

// Triangular lattice: `rows` (even) rows along x of `per_row` grains, row height r sqrt(3)/2.
inline Crystal<2> triangular(int per_row, int rows, double distance) {
  const double height = distance * std::sqrt(3.0) / 2.0;
  Crystal<2> crystal;
  crystal.box.length = {per_row * distance, rows * height};
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < per_row; ++i) {
      crystal.sites.push_back({distance * (i + 0.5 * (j % 2)), height * j});
    }
  }
  return crystal;
}

// Index of the grain created as `id` after the arrays were reordered.
template <int D>
std::size_t index_of(const Particles<D>& particles, std::uint32_t id) {
  for (std::size_t i = 0; i < particles.size(); ++i) {
    if (particles.id[i] == id) return i;
  }
  return particles.size();
}

// The paper's mix: diameters 0.7, 0.8, 0.9 and 1.0, n / 4 grains each.
inline protocol::PackingSpec paper_mix(std::int64_t n, double phi, std::uint64_t seed) {
  protocol::PackingSpec spec;
  spec.diameters = {0.7, 0.8, 0.9, 1.0};
  spec.counts = {n / 4, n / 4, n / 4, n - 3 * (n / 4)};
  spec.phi = phi;
  spec.seed = seed;
  return spec;
}

// Gives every grain a velocity with components uniform in [-scale, scale).
template <int D>
void randomize_velocities(Particles<D>& particles, double scale, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  for (std::size_t i = 0; i < particles.size(); ++i) {
    for (int d = 0; d < D; ++d) {
      const double u = static_cast<double>(engine() >> 11) * 0x1.0p-53;
      particles.velocity[d][i] = scale * (2.0 * u - 1.0);
    }
  }
}

// Total peculiar momentum sum_i m v_i.
template <int D>
Vec<D> total_momentum(const Particles<D>& particles) {
  Vec<D> momentum{};
  for (int d = 0; d < D; ++d) {
    for (double v : particles.velocity[d]) momentum[d] += particles.mass * v;
  }
  return momentum;
}

// Observables of a static configuration (all velocities taken as zero, strain rate zero) with
// the boundary at its current strain, and the contact network. The grains are copied, since
// building a list reorders them.
template <int D>
struct StaticState {
  StressSample stress;
  ContactNetwork network;
  double max_force = 0.0;  // largest net contact force on a grain
};

template <int D>
StaticState<D> observe_static(Particles<D> particles, const LeesEdwards<D>& boundary,
                              const contact::SpringDashpot& law, double skin = 0.3) {
  VerletList<D> list(2.0 * particles.max_radius(), skin);
  list.build(particles, boundary);
  const std::size_t n = particles.size();
  std::array<std::vector<double>, D> zero;
  ConstArrays<D> velocity;
  MutableArrays<D> force;
  for (int d = 0; d < D; ++d) {
    zero[d].assign(n, 0.0);
    velocity[d] = zero[d].data();
    force[d] = particles.acceleration[d].data();
  }
  StepObservables observables;
  compute_contact_forces<true>(particles, velocity, list, 0.0, law, force, &observables);
  StaticState<D> state;
  state.stress = reduce_stress<D>(observables, n, boundary.box().volume());
  state.network = analyse_contacts<D>(particles, list);
  for (std::size_t i = 0; i < n; ++i) {
    double squared = 0.0;
    for (int d = 0; d < D; ++d) squared += force[d][i] * force[d][i];
    state.max_force = std::max(state.max_force, std::sqrt(squared) * particles.mass);
  }
  return state;
}

}  // namespace granrheo::testing
