// Preparation of a jammed packing (O'Hern et al. protocol): grains at uniformly random
// positions in a periodic cube at the target packing fraction, then relaxed by FIRE to a
// mechanically stable state. The seed fixes the packing.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/box.hpp"
#include "core/particles.hpp"
#include "protocol/fire.hpp"

namespace granrheo::protocol {

struct PackingSpec {
  std::vector<double> diameters;     // one per species
  std::vector<std::int64_t> counts;  // grains per species
  double phi = 0.67;
  std::uint64_t seed = 1;
  double k = 1.0;
  // The contact law (contact/laws.hpp) whose elastic part FIRE minimises, with k.
  std::string law = "linear";
  double skin = 0.3;
  FireOptions fire;
};

template <int D>
struct Packing {
  Particles<D> particles;
  Box<D> box;
  FireResult relaxation;
  // false: the grains came without a FIRE result (a LAMMPS data file); relaxation is all zero.
  bool has_relaxation = true;
};

// Edge of the cubic box that holds the spec's grains at its packing fraction.
double packing_box_side(const PackingSpec& spec, int dimension);

// Grains placed at random, not yet relaxed.
template <int D>
Packing<D> random_packing(const PackingSpec& spec);

// random_packing followed by FIRE.
template <int D>
Packing<D> prepare_packing(const PackingSpec& spec);

}  // namespace granrheo::protocol
