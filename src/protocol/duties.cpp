#include "protocol/duties.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace granrheo::protocol {

namespace {

Step next_multiple(Step n, Step every) { return (n + every - 1) / every * every; }

}  // namespace

template <int D>
Step Checkpoints<D>::next_boundary(Step n) const {
  Step next = kNoBoundary;
  if (every_ > 0) next = next_multiple(n, every_);
  if (interval_s_ > 0.0) next = std::min(next, next_multiple(n, kClockPollSteps));
  return next;
}

template <int D>
void Checkpoints<D>::save(RunContext<D>& context, Step n) {
  context.state.step = n;
  context.state.wall_time_s = context.wall_time_s();
  save_(context.simulation, context.state);
  last_save_s_ = context.elapsed_s();
}

template <int D>
void Checkpoints<D>::at_boundary(RunContext<D>& context, Step n) {
  if (n >= context.steps) {
    // A resumed run that was already complete has nothing new to save.
    if (n != context.first_step || context.first_step == 0) save(context, n);
    return;
  }
  if (context.stop_requested) {
    save(context, n);
    return;
  }
  if (n == context.first_step) return;
  const bool by_steps = every_ > 0 && n % every_ == 0;
  const bool by_time = interval_s_ > 0.0 && context.elapsed_s() - last_save_s_ >= interval_s_;
  if (by_steps || by_time) save(context, n);
}

template <int D>
void Frames<D>::at_boundary(RunContext<D>& context, Step n) {
  if (n >= context.steps || n % every_ != 0 || context.stop_requested) return;
  const Particles<D>& particles = context.simulation.particles;
  LeesEdwards<D> boundary = context.simulation.boundary;
  const double t = time_at(n, context.run.dt);
  boundary.set_time(t);  // the run's boundary still holds t_{n-1} before step n
  for (int d = 0; d < D; ++d) grains_.position[d] = particles.position[d];
  grains_.radius = particles.radius;  // wrap() takes the grain count from the radii
  boundary.wrap(grains_);
  const std::size_t count = particles.size();
  position_.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    position_[i] = {0.0, 0.0, 0.0};
    for (int d = 0; d < D; ++d) position_[i][d] = grains_.position[d][i];
  }
  Frame frame;
  frame.step = n;
  frame.t = t;
  frame.gamma = boundary.strain();
  frame.dimension = D;
  for (int d = 0; d < D; ++d) frame.box_length[d] = boundary.box().length[d];
  frame.tilt = boundary.tilt();
  frame.position = position_;
  frame.radius = particles.radius;
  frame.id = particles.id;
  sink_(frame);
}

template <int D>
void StabilityWatch<D>::begin(RunContext<D>& context) {
  // Also when a resumed run is already at its end: its summary then still holds a check.
  check(context, context.first_step, false);
}

template <int D>
Step StabilityWatch<D>::next_boundary(Step n) const {
  return checked_ && recheck_builds_ > 0 ? next_multiple(n, kPollSteps) : kNoBoundary;
}

template <int D>
void StabilityWatch<D>::at_boundary(RunContext<D>& context, Step n) {
  if (!checked_ || recheck_builds_ <= 0 || n >= context.steps || context.stop_requested) return;
  if (context.simulation.list.builds() - builds_at_last_check_ < recheck_builds_) return;
  check(context, n, true);
}

template <int D>
void StabilityWatch<D>::check(RunContext<D>& context, Step n, bool recheck) {
  const auto started = std::chrono::steady_clock::now();
  const StabilityCheck result =
      check_stability(context.simulation, context.run, n, &warm_start_, recheck);
  RunStats& stats = context.stats;
  stats.stability_time_s +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (!checked_) stats.stability = result;
  if (!checked_ || closer_to_limit(result, stats.stability_worst)) {
    stats.stability_worst = result;
    stats.stability_worst_step = n;
  }
  ++stats.stability_checks;
  checked_ = true;
  builds_at_last_check_ = context.simulation.list.builds();
  if (report_) report_(result, n);
}

template <int D>
void ProgressReport<D>::at_boundary(RunContext<D>& context, Step n) {
  if (n >= context.steps || n % every_ != 0) return;
  sink_({n, context.first_step, context.steps, time_at(n, context.run.dt), context.elapsed_s()});
}

template <int D>
void ProgressReport<D>::finish(RunContext<D>& context, Step n) {
  if (context.stats.interrupted) return;
  sink_({n, context.first_step, context.steps, time_at(n, context.run.dt), context.elapsed_s()});
}

void check_blow_up(Step step, double t, const StressSample& stress) {
  if (!std::isfinite(stress.shear_stress) || !std::isfinite(stress.pressure)) {
    throw SimulationError(fmt::format(
        "simulation blew up at step {} (t = {:.6g}): the stress is not finite; try a smaller "
        "integrator.dt",
        step, t));
  }
  if (stress.max_overlap_ratio > 0.5) {
    throw SimulationError(fmt::format(
        "simulation blew up at step {} (t = {:.6g}): an overlap reached {:.2f} of a diameter "
        "(limit 0.5); try a smaller integrator.dt or shear rate",
        step, t, stress.max_overlap_ratio));
  }
}

template <int D>
void BlowUpGuard<D>::on_row(RunContext<D>& /*context*/, const OutputRow& row) {
  check_blow_up(row.step, row.t, row.stress);
}

template class Checkpoints<2>;
template class Checkpoints<3>;
template class Frames<2>;
template class Frames<3>;
template class StabilityWatch<2>;
template class StabilityWatch<3>;
template class ProgressReport<2>;
template class ProgressReport<3>;
template class BlowUpGuard<2>;
template class BlowUpGuard<3>;

}  // namespace granrheo::protocol
