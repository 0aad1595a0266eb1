// The step loop of every shear run, and the duties it serves.
//
// A run is `total_steps(run)` steps of one Simulation<D> under `run.strain`, whatever the
// protocol. The loop itself only steps; everything else a run does is a duty (RunDuty): the
// output rows' consumers, frames, checkpoints, the stop request and step budget, the blow-up
// guard, the stability check and progress (protocol/duties.hpp). Each is written once and
// serves every protocol.
//
// Boundaries and rows. Boundary n is the moment between steps n - 1 and n: n steps are done and
// the grains are at t_n = n dt. A duty says at which boundary it next wants to act
// (next_boundary) and the loop calls it there (at_boundary), in the order of the duty list, so
// between two such boundaries a step costs one compare and one relaxed atomic load (the stop
// flag), no virtual call. Every run.output_every steps the step is taken with its observables
// and the row of step n (the state at t_n) goes to every duty's on_row. After the last step the
// loop stops at boundary `steps`, and every duty's finish is called.
//
// A duty may ask the run to stop (RunContext::request_stop); the duties after it at that
// boundary still act (a checkpoint duty saves), and the loop returns with RunStats::interrupted.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "protocol/preparation.hpp"
#include "protocol/shear_run.hpp"
#include "protocol/simulation.hpp"

namespace granrheo::protocol {

inline constexpr Step kNoBoundary = std::numeric_limits<Step>::max();

template <int D>
struct RunContext {
  Simulation<D>& simulation;
  const ShearRun& run;
  RunState& state;
  RunStats& stats;
  Step steps = 0;       // total_steps(run)
  Step first_step = 0;  // where this invocation started
  double earlier_wall_time_s = 0.0;
  std::chrono::steady_clock::time_point start;
  bool stop_requested = false;

  double elapsed_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  double wall_time_s() const { return earlier_wall_time_s + elapsed_s(); }
  void request_stop() { stop_requested = true; }
};

template <int D>
class RunDuty {
 public:
  RunDuty() = default;
  RunDuty(const RunDuty&) = delete;
  RunDuty& operator=(const RunDuty&) = delete;
  virtual ~RunDuty() = default;

  // Before the first step, before the run's clock starts (the stability check of the starting
  // configuration, which the stepping time leaves out as it leaves out the preparation).
  virtual void begin(RunContext<D>& /*context*/) {}
  // The first boundary m >= n at which this duty wants at_boundary; kNoBoundary: none.
  virtual Step next_boundary(Step /*n*/) const { return kNoBoundary; }
  virtual void at_boundary(RunContext<D>& /*context*/, Step /*n*/) {}
  // The row of step n, right after that step.
  virtual void on_row(RunContext<D>& /*context*/, const OutputRow& /*row*/) {}
  // Once the loop has ended, at boundary `n` (the end, or where it stopped).
  virtual void finish(RunContext<D>& /*context*/, Step /*n*/) {}
};

template <int D>
using RunDuties = std::vector<std::unique_ptr<RunDuty<D>>>;

// Replaces a freshly assembled simulation's state and the run state by a checkpoint's.
template <int D>
using Restore = std::function<void(Simulation<D>&, RunState&)>;

// Assembles the simulation from `packing` under run.strain (a resumed run: from the
// checkpoint's grains, then `restore`), and steps it to the end or until a duty stops it. The
// stop flag (set asynchronously by a signal handler, read once per step) makes the loop visit
// its duties at the next boundary, where the stop-request duty acts on it.
template <int D>
RunStats run_shear(Packing<D> packing, const ShearRun& run, const RunDuties<D>& duties,
                   const std::atomic<int>* stop_flag = nullptr, const Restore<D>& restore = {});

// The stability of `run`'s integrator on the contacts of `simulation` at step n: its contacts
// are found again at r_n with a scratch contact set, and their spectrum is compared with the
// scheme's limit (integrate/stability.hpp). It sets the boundary's time to t_n and refreshes the
// list's image shifts, both of which step n sets again before it uses them; the grains, the list
// and the integrator are only read, so the run's bits are the same with the check as without.
// `warm_start` (optional) carries the power iteration's vector from one check to the next; a
// recheck (`recheck`) stops the iteration sooner (50 sweeps, 1e-3 relative change): any
// Rayleigh quotient is a lower bound on the largest eigenvalue, and the warm start is already
// close to the stiffest mode. For a frictional law the linearised step is iterated too
// (integrate/frictional_stability.hpp), from rest each time, 300 steps on a recheck.
template <int D>
StabilityCheck check_stability(Simulation<D>& simulation, const ShearRun& run, Step n,
                               std::vector<double>* warm_start = nullptr, bool recheck = false);

}  // namespace granrheo::protocol
