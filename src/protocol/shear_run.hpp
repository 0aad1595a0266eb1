// What a shear run is made of and what it hands out: the run's settings (ShearRun: a strain
// protocol and the integrator and output settings), its rows, frames and progress, and the
// state a checkpoint keeps. The step loop that produces them is protocol/run_driver.hpp.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <stdexcept>

#include "contact/laws.hpp"
#include "core/strain_protocol.hpp"
#include "core/time.hpp"
#include "integrate/stability.hpp"
#include "observe/contacts.hpp"
#include "observe/stress.hpp"

namespace granrheo::protocol {

struct ShearRun {
  StrainProtocol strain = StrainProtocol::oscillatory(1.0, 1e-2, 2.0, 1.0);
  double dt = 0.2;
  contact::AnyLaw law = contact::spring_dashpot(1.0, 1.0);  // the paper's k = eta = 1
  double skin = 0.3;
  int velocity_corrections = 1;
  Step output_every = 10;
  Step trajectory_every = 0;  // a Frame every this many steps from step 0; 0: no frames
  // Checkpoints every this many steps, 0: none by step count; and whenever this much
  // wall-clock time has passed since the last one, 0: none by time. A run also checkpoints
  // when it completes and when it is asked to stop.
  Step checkpoint_every = 0;
  double checkpoint_interval_s = 0.0;
  // The stability check is repeated at the first boundary (looked at every 64 steps) after
  // every this many neighbor-list rebuilds (the contact network rearranges under large strain); 0:
  // only before the first step.
  std::int64_t stability_recheck_builds = 128;
  // The steps of a frictional law's stability check (integrate/frictional_stability.hpp) before
  // the first step; a recheck takes at most kFrictionalRecheckSteps. Fewer resolve less: tests
  // that resume at every step take a few.
  int frictional_check_steps = kFrictionalCheckSteps;
};

// Number of steps of the whole protocol (the last partial step is completed).
Step total_steps(const ShearRun& run);

// Output interval: about 1000 rows per period of a single-frequency protocol, 200 per shortest
// period of a frequency sweep; for a linear protocol (steady, relaxation) a row per 1e-3 of
// strain or 2000 rows in all, whichever is more often.
Step auto_output_every(const ShearRun& run);

struct OutputRow {
  Step step = 0;
  double t = 0.0;
  double gamma = 0.0;
  double gamma_dot = 0.0;
  std::int64_t cycle = 0;  // completed periods at t (StrainProtocol::cycle)
  bool transient = false;  // StrainProtocol::transient
  StressSample stress;
  ContactNetwork network;
};

// The protocol's columns of the row of step n (t = n dt); the observables are the caller's.
OutputRow protocol_row(const StrainProtocol& strain, Step n, double dt);

// A snapshot of the grains at step n: positions r_n at t_n = n dt, the time of row n (before the
// step is taken). Dimension-free, so that one writer serves 2D and 3D: positions have three
// components, z = 0 in 2D. The spans point into the run's own buffers and the grains, and are
// valid only during the call that hands the frame out.
struct Frame {
  Step step = 0;
  double t = 0.0;
  double gamma = 0.0;
  int dimension = 3;
  std::array<double, 3> box_length{};  // L_x, L_y, L_z; L_z = 0 in 2D
  double tilt = 0.0;                   // LeesEdwards::tilt() at t: image offset mod L_x, / L_y
  // Wrapped into the primary sheared cell with LeesEdwards::wrap's mapping:
  // 0 <= x - tilt y < L_x, 0 <= y < L_y, 0 <= z < L_z. (The engine's own positions are not
  // wrapped between neighbor builds; these are a wrapped copy.)
  std::span<const std::array<double, 3>> position;
  std::span<const double> radius;
  // Particles::id: the creation index, so a grain can be followed across reorderings.
  std::span<const std::uint32_t> id;
};

struct Progress {
  Step step = 0;
  Step first_step = 0;  // where this invocation started (a resumed run starts past 0)
  Step total_steps = 0;
  double t = 0.0;
  double elapsed_s = 0.0;
};

// The run loop's own state beyond the engine's (Particles, VerletList): with them it is all a
// checkpoint needs to continue the run bit for bit.
struct RunState {
  Step step = 0;             // the next step to take; the rows and frames of earlier steps are out
  double wall_time_s = 0.0;  // time stepping so far, over all invocations
};

struct RunStats {
  Step steps = 0;            // of the whole run
  Step first_step = 0;       // the step this invocation started from (0, or a checkpoint's)
  Step last_step = 0;        // the step reached: `steps`, or where the run was stopped
  bool interrupted = false;  // stopped (signal or step budget) before the end
  double wall_time_s = 0.0;  // time stepping only, preparation excluded, all invocations
  std::int64_t neighbor_builds = 0;
  // The integrator's linear stability on the contacts where this invocation started, and the
  // check closest to (or furthest beyond) the limit among it and the rechecks during the run.
  StabilityCheck stability;
  StabilityCheck stability_worst;
  Step stability_worst_step = 0;
  int stability_checks = 0;
  double stability_time_s = 0.0;  // wall-clock time of the checks (the rechecks are within
                                  // wall_time_s, the first one is not)
};

// A run that produced non-finite values or overlaps beyond half a diameter.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace granrheo::protocol
