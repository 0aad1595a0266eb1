// Jamming by compression with the run's own contact law, friction included: the protocol of a
// frictional packing, which FIRE cannot make (FIRE minimises an energy; a frictional packing
// holds tangential loads that depend on how its contacts formed, so it is not at an energy
// minimum).
//
// The box shrinks at a constant rate of packing fraction while the grains move under their
// contact forces and a weak background drag. When the pressure reaches the target, the
// compression pauses and the grains relax at fixed volume until their kinetic energy falls
// below a tolerance. If the relaxed packing still holds at least half the target pressure, it is
// jammed and the protocol ends; otherwise the compression resumes. Stopping at a small target
// pressure puts the packing just above its jamming point, phi_J + O(P / K) for a bulk modulus K.
// Silbert (Soft Matter 6, 2918, 2010) jams frictional spheres by decompression towards the same
// point; Agnolin & Roux (PRE 76, 061302, 2007) show how the assembling protocol sets the state.
//
// The affine compression scales every position and the box by f = (phi / phi')^(1/d) between
// two steps; the neighbor list scales its tracked displacements with them
// (VerletList::record_scaling). Peculiar velocities are kept, and the velocities the contacts
// see are peculiar: the dashpots do not feel the affine closing velocity (1 - f) r / dt of a
// pair. So the compression's history differs from a growth of the grains by that viscous term
// (at the study's rate, comparable to the contact forces at P = 1e-4), but the relaxed end
// state, at rest, does not depend on it.
//
// The drag multiplies the peculiar velocities and spins by exp(-drag dt) after every step. A
// static packing is unchanged by it; it only lets free grains come to rest, which the contact
// dashpots alone do by collisions, slowly.
#pragma once

#include <atomic>
#include <functional>

#include "core/time.hpp"
#include "observe/contacts.hpp"
#include "observe/stress.hpp"
#include "protocol/simulation.hpp"

namespace granrheo::protocol {

struct CompressionOptions {
  double rate = 1e-4;                // d phi / dt while compressing (docs/friction.md)
  double drag = 0.1;                 // background damping rate, 1 / time
  double target_pressure = 1e-4;     // units of k / sigma_0 (3D) or k (2D)
  double kinetic_tolerance = 1e-14;  // relaxed once E_kin / N is below this
  Step observe_every = 50;           // steps between observations (rows, decisions)
  double max_phi = 0.95;             // the protocol fails beyond this packing fraction
  Step max_steps = 50'000'000;
  const std::atomic<int>* stop = nullptr;  // a nonzero value stops at the next observation
};

struct CompressionRow {
  Step step = 0;
  double t = 0.0;
  double phi = 0.0;
  bool compressing = true;  // false while relaxing at fixed volume
  StressSample stress;
  ContactNetwork network;
};

enum class CompressionOutcome { jammed, interrupted, phi_limit, step_limit };

struct CompressionResult {
  CompressionOutcome outcome = CompressionOutcome::jammed;
  Step steps = 0;
  int relaxations = 0;  // pauses of the compression at the target pressure
  CompressionRow last;  // the final observation: the jammed packing's state when jammed
};

// Compresses `simulation` (a periodic box at rest strain; its grains' volume fraction is `phi`)
// under `options`, calling `on_row` at every observation. Throws SimulationError on non-finite
// values or overlaps beyond half a diameter.
template <int D>
CompressionResult compress_to_pressure(Simulation<D>& simulation, double phi,
                                       const CompressionOptions& options,
                                       const std::function<void(const CompressionRow&)>& on_row);

const char* outcome_name(CompressionOutcome outcome);

}  // namespace granrheo::protocol
