// Particle state as a structure of arrays.
//
// Positions are lab-frame coordinates; velocities are *peculiar* velocities p_i / m (paper
// eqs. 3-4: the velocity relative to the streaming flow gamma_dot y e_x). `acceleration` holds
// the total dp/dt / m of the last force evaluation, which the integrator's velocity predictor
// needs. All grains share one mass (the paper's identical mass m).
//
// Grains rotate only under a frictional contact law (enable_rotation): `spin` is the lab-frame
// angular velocity at half steps, as `velocity` is (one component, about z, for disks; three
// for spheres), and `spin_acceleration` the torque / I of the last evaluation, with the moment
// of inertia I = c m R^2 of a uniform disk (c = 1/2) or sphere (c = 2/5). Without friction both
// are empty and cost nothing.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec.hpp"

namespace granrheo {

template <int D>
struct Particles {
  static constexpr int kSpinComponents = D == 2 ? 1 : 3;
  // I = kInertiaFactor m R^2: uniform disk (2D) or sphere (3D).
  static constexpr double kInertiaFactor = D == 2 ? 0.5 : 0.4;

  std::array<std::vector<double>, D> position;
  std::array<std::vector<double>, D> velocity;
  std::array<std::vector<double>, D> acceleration;
  std::vector<double> radius;
  // Creation index of each grain: the arrays are reordered for locality, ids are not.
  std::vector<std::uint32_t> id;
  double mass = 1.0;
  std::array<std::vector<double>, kSpinComponents> spin;
  std::array<std::vector<double>, kSpinComponents> spin_acceleration;

  std::size_t size() const { return radius.size(); }
  bool rotates() const { return !spin[0].empty(); }

  // Spins at rest for every grain (a frictional law's run); kept by resize and permute after.
  void enable_rotation() {
    for (int a = 0; a < kSpinComponents; ++a) {
      spin[a].assign(size(), 0.0);
      spin_acceleration[a].assign(size(), 0.0);
    }
  }

  void resize(std::size_t n) {
    for (int d = 0; d < D; ++d) {
      position[d].assign(n, 0.0);
      velocity[d].assign(n, 0.0);
      acceleration[d].assign(n, 0.0);
    }
    const bool rotating = !spin[0].empty();
    for (int a = 0; a < kSpinComponents; ++a) {
      spin[a].assign(rotating ? n : 0, 0.0);
      spin_acceleration[a].assign(rotating ? n : 0, 0.0);
    }
    radius.assign(n, 0.0);
    id.resize(n);
    for (std::size_t i = 0; i < n; ++i) id[i] = static_cast<std::uint32_t>(i);
  }

  Vec<D> position_of(std::size_t i) const {
    Vec<D> r;
    for (int d = 0; d < D; ++d) r[d] = position[d][i];
    return r;
  }

  Vec<D> velocity_of(std::size_t i) const {
    Vec<D> v;
    for (int d = 0; d < D; ++d) v[d] = velocity[d][i];
    return v;
  }

  // The whole state, for checkpoints: one function serves both directions (the archive either
  // writes or reads each field), so reading and writing cannot drift apart.
  template <class Archive>
  void visit_state(Archive& archive) {
    for (int d = 0; d < D; ++d) {
      archive("position", position[d]);
      archive("velocity", velocity[d]);
      archive("acceleration", acceleration[d]);
    }
    archive("radius", radius);
    archive("id", id);
    archive("mass", mass);
  }

  // The spins, for a frictional run's checkpoint (a section of their own, after the rest, so
  // that a frictionless state's bytes are those of before there were spins).
  template <class Archive>
  void visit_spins(Archive& archive) {
    for (int a = 0; a < kSpinComponents; ++a) {
      archive("spin", spin[a]);
      archive("spin_acceleration", spin_acceleration[a]);
    }
  }

  double max_radius() const { return radius.empty() ? 0.0 : *std::ranges::max_element(radius); }

  // Reorders every per-grain array so that new index k holds old index order[k].
  // The scratch buffers keep their capacity between calls, so reordering does not allocate.
  void permute(const std::vector<std::uint32_t>& order, std::vector<double>& scratch,
               std::vector<std::uint32_t>& scratch_id) {
    const std::size_t n = size();
    scratch.resize(n);
    scratch_id.resize(n);
    auto apply = [&](std::vector<double>& values) {
      for (std::size_t k = 0; k < n; ++k) scratch[k] = values[order[k]];
      values.swap(scratch);
    };
    for (int d = 0; d < D; ++d) {
      apply(position[d]);
      apply(velocity[d]);
      apply(acceleration[d]);
    }
    apply(radius);
    if (rotates()) {
      for (int a = 0; a < kSpinComponents; ++a) {
        apply(spin[a]);
        apply(spin_acceleration[a]);
      }
    }
    for (std::size_t k = 0; k < n; ++k) scratch_id[k] = id[order[k]];
    id.swap(scratch_id);
  }
};

}  // namespace granrheo
