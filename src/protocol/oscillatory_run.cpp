#include "protocol/oscillatory_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "protocol/simulation.hpp"

namespace granrheo::protocol {

namespace {

// Builds Frames: a wrapped copy of the positions, so that the run's own grains are untouched.
template <int D>
class FrameBuilder {
 public:
  explicit FrameBuilder(const LeesEdwards<D>& boundary) : boundary_(boundary) {}

  void emit(const Particles<D>& particles, Step n, double t, const FrameSink& sink) {
    boundary_.set_time(t);  // the run's boundary still holds t_{n-1} before step n
    for (int d = 0; d < D; ++d) grains_.position[d] = particles.position[d];
    grains_.radius = particles.radius;  // wrap() takes the grain count from the radii
    boundary_.wrap(grains_);
    const std::size_t count = particles.size();
    position_.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      position_[i] = {0.0, 0.0, 0.0};
      for (int d = 0; d < D; ++d) position_[i][d] = grains_.position[d][i];
    }
    Frame frame;
    frame.step = n;
    frame.t = t;
    frame.gamma = boundary_.strain();
    frame.dimension = D;
    for (int d = 0; d < D; ++d) frame.box_length[d] = boundary_.box().length[d];
    frame.tilt = boundary_.tilt();
    frame.position = position_;
    frame.radius = particles.radius;
    frame.id = particles.id;
    sink(frame);
  }

 private:
  LeesEdwards<D> boundary_;
  Particles<D> grains_;
  std::vector<std::array<double, 3>> position_;
};

}  // namespace

Step total_steps(const ShearRun& run) {
  // The small allowance keeps an exact multiple (e.g. a period of 100 dt) from gaining a step.
  return static_cast<Step>(std::ceil(run.cycles * run.strain.period() / run.dt - 1e-9));
}

Step auto_output_every(const ShearRun& run, double rows_per_cycle) {
  const double steps_per_cycle = run.strain.period() / run.dt;
  return std::max<Step>(1, static_cast<Step>(std::llround(steps_per_cycle / rows_per_cycle)));
}

namespace {

// Steps between two looks at the wall clock for run.checkpoint_interval_s.
constexpr Step kClockPollSteps = 64;

const std::atomic<int> kNeverStop{0};

}  // namespace

template <int D>
StabilityCheck check_stability(Simulation<D>& simulation, const ShearRun& run, Step n) {
  const Particles<D>& particles = simulation.particles;
  // The step sets the time and the image shifts again before it uses them.
  simulation.boundary.set_time(time_at(n, run.dt));
  simulation.list.update_images(simulation.boundary);
  StabilityCheck check;
  check.checked = true;
  // A list due for a rebuild may miss contacts: fewer contacts only lower L's eigenvalues, so
  // the lower bound holds, the upper one not.
  check.upper_bound_valid = !simulation.list.needs_rebuild();
  {
    ContactSet<D> contacts;
    std::array<std::vector<double>, D> scratch;
    MutableArrays<D> acceleration;
    for (int d = 0; d < D; ++d) {
      scratch[d].resize(particles.size());
      acceleration[d] = scratch[d].data();
    }
    contacts.find_and_apply_at_rest(particles, simulation.list, simulation.integrator.law(),
                                    acceleration);
    scratch = {};
    check.spectrum = contact_spectrum<D>(particles.size(), contacts);
  }
  const double mass = particles.mass;
  check.eigenvalue_limit =
      stable_eigenvalue_limit(run.dt, run.k, run.eta, mass, run.velocity_corrections);
  const double damping_dt_per_eigenvalue = run.eta * run.dt / mass;
  check.damping_dt_lower = damping_dt_per_eigenvalue * check.spectrum.lower;
  check.damping_dt_upper = damping_dt_per_eigenvalue * check.spectrum.upper;
  check.damping_dt_limit = damping_dt_per_eigenvalue * check.eigenvalue_limit;
  check.damping_dt_limit_one_correction =
      damping_dt_per_eigenvalue * stable_eigenvalue_limit(run.dt, run.k, run.eta, mass, 1);
  check.largest_stable_dt =
      largest_stable_dt(check.spectrum.lower, run.k, run.eta, mass, run.velocity_corrections);
  return check;
}

template <int D>
RunStats run_oscillatory(Packing<D> packing, const ShearRun& run, const RowSink& sink,
                         const ProgressSink& progress, const FrameSink& frames,
                         const Checkpointing<D>& checkpointing, const StabilitySink& stability) {
  const OscillatoryStrain strain = run.strain;
  LeesEdwards<D> boundary(
      packing.box, [strain](double t) { return strain.strain(t); },
      [strain](double t) { return strain.strain_rate(t); });
  Simulation<D> simulation(std::move(packing.particles), std::move(boundary),
                           contact::spring_dashpot(run.k, run.eta), run.dt, run.skin,
                           run.velocity_corrections);
  RunState state;
  if (checkpointing.restore) checkpointing.restore(simulation, state);
  const Step steps = total_steps(run);
  const Step first_step = state.step;
  const double period = strain.period();
  const double last_cycle_start = (run.cycles - 1.0) * period;
  RunStats stats;
  stats.steps = steps;
  stats.first_step = first_step;
  if (first_step < steps) {
    stats.stability = check_stability(simulation, run, first_step);
    if (stability) stability(stats.stability);
  }
  const double earlier_wall_time_s = state.wall_time_s;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  double last_checkpoint_s = 0.0;
  auto save = [&](Step step) {
    state.step = step;
    state.wall_time_s = earlier_wall_time_s + elapsed();
    if (checkpointing.save) checkpointing.save(simulation, state);
    last_checkpoint_s = elapsed();
  };
  const std::atomic<int>& stop = checkpointing.stop ? *checkpointing.stop : kNeverStop;
  // The step at which the clock, the step count and stop_at are next looked at: one compare
  // per step in the loop.
  auto next_check_after = [&](Step step) {
    Step next = step + kClockPollSteps;
    if (run.checkpoint_every > 0) {
      next = std::min(next, (step / run.checkpoint_every + 1) * run.checkpoint_every);
    }
    if (checkpointing.stop_at > step) next = std::min(next, checkpointing.stop_at);
    return next;
  };
  Step next_check = next_check_after(first_step);
  const Step progress_every = std::max<Step>(1, steps / 200);
  std::optional<FrameBuilder<D>> frame_builder;
  if (frames && run.trajectory_every > 0) frame_builder.emplace(simulation.boundary);
  ContactScratch contact_scratch;
  Step n = first_step;
  const bool stop_before_start = first_step < steps && (stop.load(std::memory_order_relaxed) != 0 ||
                                                        checkpointing.stop_at == first_step);
  if (stop_before_start) {
    save(first_step);
    stats.interrupted = true;
  }
  for (; n < steps && !stats.interrupted; ++n) {
    if (frame_builder && n % run.trajectory_every == 0) {
      frame_builder->emit(simulation.particles, n, time_at(n, run.dt), frames);
    }
    if (n % run.output_every != 0) {
      simulation.step(n);
    } else {
      OutputRow row;
      row.step = n;
      row.t = time_at(n, run.dt);
      row.gamma = strain.strain(row.t);
      row.gamma_dot = strain.strain_rate(row.t);
      row.cycle = static_cast<std::int64_t>(std::floor(row.t / period));
      row.transient = row.t < run.transient_cycles * period;
      row.stress = simulation.step_observed(n);
      row.network = analyse_contacts<D>(simulation.particles.size(),
                                        simulation.integrator.contacts(), contact_scratch);
      if (!std::isfinite(row.stress.shear_stress) || !std::isfinite(row.stress.pressure)) {
        throw SimulationError(fmt::format(
            "simulation blew up at step {} (t = {:.6g}): the stress is not finite; try a smaller "
            "integrator.dt",
            n, row.t));
      }
      if (row.stress.max_overlap_ratio > 0.5) {
        throw SimulationError(fmt::format(
            "simulation blew up at step {} (t = {:.6g}): an overlap reached {:.2f} of a diameter "
            "(limit 0.5); try a smaller integrator.dt or shear rate",
            n, row.t, row.stress.max_overlap_ratio));
      }
      if (row.t >= last_cycle_start) {
        state.shear_stress_max_last_cycle =
            std::max(state.shear_stress_max_last_cycle, row.stress.shear_stress);
        state.shear_stress_min_last_cycle =
            std::min(state.shear_stress_min_last_cycle, row.stress.shear_stress);
      }
      sink(row);
    }
    if (progress && n % progress_every == 0) {
      progress({n, first_step, steps, time_at(n, run.dt) / period, elapsed()});
    }
    const Step done = n + 1;
    if (done == next_check || stop.load(std::memory_order_relaxed) != 0) {
      next_check = next_check_after(done);
      if (done == steps) continue;  // the end checkpoint follows the loop
      const bool stop_now =
          stop.load(std::memory_order_relaxed) != 0 || done == checkpointing.stop_at;
      const bool due = stop_now || (run.checkpoint_every > 0 && done % run.checkpoint_every == 0) ||
                       (run.checkpoint_interval_s > 0.0 &&
                        elapsed() - last_checkpoint_s >= run.checkpoint_interval_s);
      if (due) save(done);
      if (stop_now) stats.interrupted = true;
    }
  }
  if (!stats.interrupted && (n != first_step || first_step == 0)) save(steps);
  stats.last_step = stats.interrupted ? state.step : steps;
  stats.wall_time_s = earlier_wall_time_s + elapsed();
  stats.neighbor_builds = simulation.list.builds();
  stats.shear_stress_max_last_cycle = state.shear_stress_max_last_cycle;
  stats.shear_stress_min_last_cycle = state.shear_stress_min_last_cycle;
  if (progress && !stats.interrupted) {
    progress({steps, first_step, steps, time_at(steps, run.dt) / period, elapsed()});
  }
  return stats;
}

template RunStats run_oscillatory<2>(Packing<2>, const ShearRun&, const RowSink&,
                                     const ProgressSink&, const FrameSink&, const Checkpointing<2>&,
                                     const StabilitySink&);
template RunStats run_oscillatory<3>(Packing<3>, const ShearRun&, const RowSink&,
                                     const ProgressSink&, const FrameSink&, const Checkpointing<3>&,
                                     const StabilitySink&);
template StabilityCheck check_stability<2>(Simulation<2>&, const ShearRun&, Step);
template StabilityCheck check_stability<3>(Simulation<3>&, const ShearRun&, Step);

}  // namespace granrheo::protocol
