// The oscillatory shear driver: shears a prepared packing with the paper's protocol and hands
// one row of observables every `output_every` steps to a sink (the CSV writer, a test, ...),
// and optionally a snapshot of the grains every `trajectory_every` steps to a frame sink.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>

#include "core/time.hpp"
#include "integrate/stability.hpp"
#include "observe/contacts.hpp"
#include "observe/stress.hpp"
#include "protocol/oscillatory_strain.hpp"
#include "protocol/preparation.hpp"

namespace granrheo::protocol {

struct ShearRun {
  OscillatoryStrain strain;
  double cycles = 2.0;
  double transient_cycles = 1.0;
  double dt = 0.2;
  double k = 1.0;
  double eta = 1.0;
  double skin = 0.3;
  int velocity_corrections = 1;
  Step output_every = 10;
  Step trajectory_every = 0;  // a Frame every this many steps from step 0; 0: no frames
  // Checkpoints (Checkpointing::save) every this many steps, 0: none by step count; and
  // whenever this much wall-clock time has passed since the last one, 0: none by time. A run
  // also checkpoints when it completes and when it is asked to stop.
  Step checkpoint_every = 0;
  double checkpoint_interval_s = 0.0;
};

struct OutputRow {
  Step step = 0;
  double t = 0.0;
  double gamma = 0.0;
  double gamma_dot = 0.0;
  std::int64_t cycle = 0;  // completed cycles at t
  bool transient = false;  // t before transient_cycles periods
  StressSample stress;
  ContactNetwork network;
};

// A snapshot of the grains at step n: positions r_n at t_n = n dt, the time of row n (before the
// step is taken). Dimension-free, so that one writer serves 2D and 3D: positions have three
// components, z = 0 in 2D. The spans point into the run's own buffers and the grains, and are
// valid only during the FrameSink call.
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
  Step first_step = 0;  // where this session started (a resumed run starts past 0)
  Step total_steps = 0;
  double cycle = 0.0;  // cycles done, fractional
  double elapsed_s = 0.0;
};

struct RunStats {
  Step steps = 0;            // of the whole run
  Step first_step = 0;       // the step this session started from (0, or a checkpoint's)
  Step last_step = 0;        // the step reached: `steps`, or where the run was stopped
  bool interrupted = false;  // stopped (Checkpointing::stop or stop_at) before the end
  double wall_time_s = 0.0;  // time stepping only, preparation excluded, all sessions
  std::int64_t neighbor_builds = 0;
  double shear_stress_max_last_cycle = 0.0;
  double shear_stress_min_last_cycle = 0.0;
  // The linear stability of the integrator on the contacts where this session started.
  StabilityCheck stability;
};

// A run that produced non-finite values or overlaps beyond half a diameter.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The run loop's own state beyond the engine's (Particles, VerletList): with them it is all a
// checkpoint needs to continue the run bit for bit.
struct RunState {
  Step step = 0;  // the next step to take; the rows and frames of earlier steps are out
  double shear_stress_max_last_cycle = -std::numeric_limits<double>::infinity();
  double shear_stress_min_last_cycle = std::numeric_limits<double>::infinity();
  double wall_time_s = 0.0;  // time stepping so far, over all sessions
};

template <int D>
struct Simulation;

// Checkpoint and restart hooks of a run. `save` gets the state before step `state.step`: the
// rows and frames of all earlier steps have been handed to the sinks. It is called every
// run.checkpoint_every steps, after run.checkpoint_interval_s of wall-clock time, when the run
// completes and when it stops; an exception from it ends the run.
template <int D>
struct Checkpointing {
  // Replaces the freshly assembled simulation's state and the run state by a checkpoint's.
  std::function<void(Simulation<D>&, RunState&)> restore;
  std::function<void(Simulation<D>& simulation, const RunState& state)> save;
  // Set asynchronously (a signal handler): the run finishes the current step, saves and
  // returns with RunStats::interrupted. Read once per step.
  const std::atomic<int>* stop = nullptr;
  // Stop the same way once this step is reached (-1: never); a step budget, and the tests'
  // way of interrupting a run at a chosen step.
  Step stop_at = -1;
};

// Number of steps for `cycles` periods (the last partial step is completed).
Step total_steps(const ShearRun& run);

// Output interval giving about `rows_per_cycle` rows per period.
Step auto_output_every(const ShearRun& run, double rows_per_cycle = 1000.0);

using RowSink = std::function<void(const OutputRow&)>;
using ProgressSink = std::function<void(const Progress&)>;
using FrameSink = std::function<void(const Frame&)>;
using StabilitySink = std::function<void(const StabilityCheck&)>;

// `frames` is called every run.trajectory_every steps, from step 0 (never when either is unset;
// it then costs nothing). With `checkpointing.restore`, the run continues from the restored
// step; `packing` must then hold the checkpoint's grains and box (the simulation is assembled
// from them before its state is replaced). Before the first step the integrator's stability
// is checked on the contacts of the starting configuration (check_stability) and handed to
// `stability`, then kept in RunStats.
template <int D>
RunStats run_oscillatory(Packing<D> packing, const ShearRun& run, const RowSink& sink,
                         const ProgressSink& progress, const FrameSink& frames = {},
                         const Checkpointing<D>& checkpointing = {},
                         const StabilitySink& stability = {});

// The stability of `run`'s integrator on the contacts of `simulation` at step n: its contacts
// are found again at r_n with a scratch contact set, and their spectrum is compared with the
// scheme's limit (integrate/stability.hpp). It sets the boundary's time to t_n and refreshes the
// list's image shifts, both of which step n sets again before it uses them; the grains, the list
// and the integrator are only read, so the run's bits are the same with the check as without.
template <int D>
StabilityCheck check_stability(Simulation<D>& simulation, const ShearRun& run, Step n);

}  // namespace granrheo::protocol
