// Large jammed packings for benchmarks by periodic replication.
//
// Relaxing N = 1e6 random grains with FIRE to a residual force of 1e-10 takes far longer than
// shearing them for a benchmark. A jammed packing in a periodic box is also jammed when copied
// k times along every edge of a box k times as large: every grain sees the same neighbors at the
// same separations (the copies are each other's periodic images), so every net force stays below
// the tolerance, and the packing fraction and the species mix are unchanged. The tiled packing
// is periodic with the small box's period until the shear's round-off breaks the symmetry; its
// per-step cost is that of any packing of its size, which is what the benchmarks measure.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "protocol/preparation.hpp"

namespace granrheo::bench {

struct Tiling {
  std::int64_t cell_grains = 0;  // grains of the packing that is prepared and copied
  int copies_per_edge = 1;       // k: the tiled packing holds k^D cells
};

// The fewest copies per edge k for which N / k^D is a whole number of grains, a multiple of
// `species` (equal counts per species) and at most `max_cell_grains`. Throws when there is none.
inline Tiling plan_tiling(std::int64_t n, int dimension, std::int64_t max_cell_grains,
                          std::int64_t species) {
  for (int k = 1;; ++k) {
    const auto cells = static_cast<std::int64_t>(std::llround(std::pow(k, dimension)));
    if (cells > n) break;
    if (n % cells != 0) continue;
    const std::int64_t cell_grains = n / cells;
    if (cell_grains % species == 0 && cell_grains <= max_cell_grains) return {cell_grains, k};
  }
  throw std::invalid_argument("no tiling of " + std::to_string(n) + " grains in " +
                              std::to_string(dimension) + "D into k^d cells of at most " +
                              std::to_string(max_cell_grains) + " grains (a multiple of " +
                              std::to_string(species) + ")");
}

// `cell` copied k times along every edge. Grain c * n_cell + i is grain i of copy c; its id is
// the cell grain's id plus c * n_cell, so ids stay unique creation indices.
template <int D>
protocol::Packing<D> tile_packing(const protocol::Packing<D>& cell, int copies_per_edge) {
  const std::size_t n_cell = cell.particles.size();
  std::size_t copies = 1;
  for (int d = 0; d < D; ++d) copies *= static_cast<std::size_t>(copies_per_edge);
  protocol::Packing<D> tiled;
  tiled.relaxation = cell.relaxation;
  for (int d = 0; d < D; ++d) tiled.box.length[d] = copies_per_edge * cell.box.length[d];
  tiled.particles.resize(copies * n_cell);
  tiled.particles.mass = cell.particles.mass;
  for (std::size_t c = 0; c < copies; ++c) {
    std::size_t rest = c;
    std::array<double, D> offset;
    for (int d = 0; d < D; ++d) {
      offset[d] = static_cast<double>(rest % static_cast<std::size_t>(copies_per_edge)) *
                  cell.box.length[d];
      rest /= static_cast<std::size_t>(copies_per_edge);
    }
    for (std::size_t i = 0; i < n_cell; ++i) {
      const std::size_t k = c * n_cell + i;
      for (int d = 0; d < D; ++d) {
        tiled.particles.position[d][k] = cell.particles.position[d][i] + offset[d];
        tiled.particles.velocity[d][k] = cell.particles.velocity[d][i];
      }
      tiled.particles.radius[k] = cell.particles.radius[i];
      tiled.particles.id[k] = static_cast<std::uint32_t>(cell.particles.id[i] + c * n_cell);
    }
  }
  return tiled;
}

}  // namespace granrheo::bench
