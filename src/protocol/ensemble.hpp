// Ensembles: K independent packings (seeds seed, seed + 1, ...) under the same protocol, run
// side by side, one sample per thread when there are at least as many samples as threads
// (the efficient use of a few cores at N = 4000). Each sample's result is the same bits
// whatever the thread count, and so is their mean.
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "protocol/oscillatory_run.hpp"
#include "protocol/preparation.hpp"

namespace granrheo::protocol {

struct SampleResult {
  std::uint64_t seed = 0;
  FireResult relaxation;
  double preparation_s = 0.0;
  RunStats stats;
  std::vector<OutputRow> rows;  // all of the run's rows, those before a resume included
  std::string error;            // empty when the sample completed or was stopped
  bool started = true;          // false: stopped before it was prepared (no checkpoint)
};

// A sample resumed from its checkpoint: the checkpoint's grains, box and FIRE result, and the
// rows written before the checkpoint (read back from its timeseries.csv).
template <int D>
struct ResumedSample {
  Packing<D> packing;
  double preparation_s = 0.0;
  std::vector<OutputRow> rows;
};

// Checkpoint and restart of each sample.
template <int D>
struct EnsembleCheckpointing {
  // Sample k's resume point, or nullopt: the sample is prepared and sheared afresh.
  std::function<std::optional<ResumedSample<D>>(int sample)> resume;
  // The hooks of sample k's run; `resumed` tells whether it continues from resume(k).
  std::function<Checkpointing<D>(int sample, bool resumed)> hooks;
  // Once set, samples not yet started are not started (SampleResult::started = false).
  const std::atomic<int>* stop = nullptr;
};

// Called with the sample index; calls for different samples may come from different threads.
using SampleRowSink = std::function<void(int sample, const OutputRow& row)>;
using SamplePreparedSink = std::function<void(int sample, const SampleResult& prepared)>;
using SampleFrameSink = std::function<void(int sample, const Frame& frame)>;
using SampleStabilitySink = std::function<void(int sample, const StabilityCheck& check)>;

// Runs the samples; `progress` reports sample 0 only. A sample that fails keeps its rows and
// its error message; the others run on. `frames` gets the Frames of every sample (every
// run.trajectory_every steps), tagged with the sample index like `rows`. `rows` and `frames`
// get only what this session produces (not a resumed sample's earlier rows). `stability` gets
// each sample's stability check before its first step (run_oscillatory).
template <int D>
std::vector<SampleResult> run_ensemble(const PackingSpec& spec, const ShearRun& run, int samples,
                                       const SampleRowSink& rows,
                                       const SamplePreparedSink& prepared,
                                       const ProgressSink& progress,
                                       const SampleFrameSink& frames = {},
                                       const EnsembleCheckpointing<D>& checkpointing = {},
                                       const SampleStabilitySink& stability = {});

// The ensemble average <.> of paper eq. (7), row by row (all samples share the row times):
// stresses, pressure, energies and contact numbers are averaged in sample order; the rattler
// count is the rounded mean. Uses the rows of completed samples only.
std::vector<OutputRow> ensemble_mean(const std::vector<SampleResult>& samples);

}  // namespace granrheo::protocol
