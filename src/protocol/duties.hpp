// The duties of a run (protocol/run_driver.hpp), each written once for every protocol:
//   StopRequest     the stop flag (SIGINT/SIGTERM) and a step budget
//   Checkpoints     save the state every k steps, every so many seconds, at the end and on stop
//   Frames          a snapshot of the grains every k steps
//   StabilityWatch  the integrator's stability before the first step and after rearrangements
//   ProgressReport  progress every few steps
//   BlowUpGuard     a non-finite stress or an overlap beyond half a diameter ends the run
//   RowSink         hands every row to a callback (the CSV writer, the ensemble, a test)
// Order matters at a boundary: a stop is decided first, so that the checkpoint after it saves,
// and frames come after the checkpoint (a checkpoint at step n precedes frame n, which a resumed
// run then writes).
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <vector>

#include "protocol/run_driver.hpp"

namespace granrheo::protocol {

template <int D>
class StopRequest final : public RunDuty<D> {
 public:
  // `budget`: stop once this step is reached (-1: never).
  explicit StopRequest(const std::atomic<int>* flag, Step budget = -1)
      : flag_(flag), budget_(budget) {}
  Step next_boundary(Step n) const override { return budget_ >= n ? budget_ : kNoBoundary; }
  void at_boundary(RunContext<D>& context, Step n) override {
    if ((flag_ != nullptr && flag_->load(std::memory_order_relaxed) != 0) || n == budget_) {
      context.request_stop();
    }
  }

 private:
  const std::atomic<int>* flag_;
  Step budget_;
};

template <int D>
class Checkpoints final : public RunDuty<D> {
 public:
  // `save` gets the state before step `state.step`: the rows and frames of all earlier steps
  // have been handed out. An exception from it ends the run.
  using Save = std::function<void(Simulation<D>&, const RunState&)>;
  // Every `every` steps (0: none by step count) and after `interval_s` of wall-clock time (0:
  // none by time), looked at every kClockPollSteps steps.
  Checkpoints(Step every, double interval_s, Save save)
      : every_(every), interval_s_(interval_s), save_(std::move(save)) {}
  static constexpr Step kClockPollSteps = 64;

  Step next_boundary(Step n) const override;
  void at_boundary(RunContext<D>& context, Step n) override;

 private:
  void save(RunContext<D>& context, Step n);
  Step every_;
  double interval_s_;
  Save save_;
  double last_save_s_ = 0.0;
};

template <int D>
class Frames final : public RunDuty<D> {
 public:
  using Sink = std::function<void(const Frame&)>;
  Frames(Step every, Sink sink) : every_(every), sink_(std::move(sink)) {}

  Step next_boundary(Step n) const override { return (n + every_ - 1) / every_ * every_; }
  void at_boundary(RunContext<D>& context, Step n) override;

 private:
  Step every_;
  Sink sink_;
  Particles<D> grains_;
  std::vector<std::array<double, 3>> position_;
};

template <int D>
class StabilityWatch final : public RunDuty<D> {
 public:
  // `report` gets every check (the first, before step first_step, and the rechecks).
  using Report = std::function<void(const StabilityCheck&, Step)>;
  // Rechecks at the first boundary after every `recheck_builds` list rebuilds (0: none),
  // looked at every kPollSteps steps.
  explicit StabilityWatch(std::int64_t recheck_builds, Report report = {})
      : recheck_builds_(recheck_builds), report_(std::move(report)) {}
  static constexpr Step kPollSteps = 64;

  void begin(RunContext<D>& context) override;
  Step next_boundary(Step n) const override;
  void at_boundary(RunContext<D>& context, Step n) override;

 private:
  void check(RunContext<D>& context, Step n, bool recheck);
  std::int64_t recheck_builds_;
  Report report_;
  bool checked_ = false;
  std::int64_t builds_at_last_check_ = 0;
  std::vector<double> warm_start_;
};

template <int D>
class ProgressReport final : public RunDuty<D> {
 public:
  using Sink = std::function<void(const Progress&)>;
  ProgressReport(Step every, Sink sink)
      : every_(std::max<Step>(1, every)), sink_(std::move(sink)) {}

  Step next_boundary(Step n) const override { return (n + every_ - 1) / every_ * every_; }
  void at_boundary(RunContext<D>& context, Step n) override;
  void finish(RunContext<D>& context, Step n) override;

 private:
  Step every_;
  Sink sink_;
};

// The guard's rule, for every step loop (the shear runs' BlowUpGuard, the compression): throws
// SimulationError on a non-finite stress or an overlap beyond half a diameter.
void check_blow_up(Step step, double t, const StressSample& stress);

template <int D>
class BlowUpGuard final : public RunDuty<D> {
 public:
  void on_row(RunContext<D>& context, const OutputRow& row) override;
};

template <int D>
class RowSink final : public RunDuty<D> {
 public:
  using Sink = std::function<void(const OutputRow&)>;
  explicit RowSink(Sink sink) : sink_(std::move(sink)) {}
  void on_row(RunContext<D>& /*context*/, const OutputRow& row) override { sink_(row); }

 private:
  Sink sink_;
};

}  // namespace granrheo::protocol
