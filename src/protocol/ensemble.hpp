// Ensembles: K independent packings (seeds seed, seed + 1, ...) under the same protocol, run
// side by side, one sample per thread when there are at least as many samples as threads
// (the efficient use of a few cores at N = 4000). Each sample's result is the same bits
// whatever the thread count. A single run is an ensemble of one.
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "protocol/preparation.hpp"
#include "protocol/run_driver.hpp"

namespace granrheo::protocol {

struct SampleResult {
  std::uint64_t seed = 0;
  FireResult relaxation;
  bool has_relaxation = true;  // Packing::has_relaxation
  double preparation_s = 0.0;  // FIRE, or reading the given packing
  RunStats stats;
  std::vector<OutputRow> rows;  // all of the run's rows, those before a resume included
  std::string error;            // empty when the sample completed or was stopped
  bool started = true;          // false: stopped before it was prepared (no checkpoint)
};

// A sample resumed from its checkpoint: the checkpoint's grains, box and FIRE result, the rows
// written before the checkpoint (read back from its timeseries.csv), and the restore of the
// engine's state into the simulation assembled from those grains.
template <int D>
struct ResumedSample {
  Packing<D> packing;
  double preparation_s = 0.0;
  std::vector<OutputRow> rows;
  Restore<D> restore;
};

// What the caller supplies per sample k; calls for different samples may come from different
// threads.
template <int D>
struct SampleHooks {
  // Sample k's resume point, or nullopt: the sample is prepared and sheared afresh.
  std::function<std::optional<ResumedSample<D>>(int sample)> resume;
  // Sample k's packing when it is given instead of prepared (a prepared packing file), or
  // nullopt: FIRE prepares it from the spec. Asked only when there is no resume point.
  std::function<std::optional<Packing<D>>(int sample)> packing;
  // Called once the sample's packing is ready (prepared, or resumed), before its first step.
  std::function<void(int sample, const SampleResult& prepared)> prepared;
  // The duties of sample k's run (protocol/duties.hpp). The ensemble adds its own row
  // collector after them.
  std::function<RunDuties<D>(int sample)> duties;
  // Once set, samples not yet started are not started (SampleResult::started = false), FIRE
  // stops, and the runs get it as their stop flag.
  const std::atomic<int>* stop = nullptr;
};

// Runs the samples. A sample that fails keeps its rows and its error message; the others run on.
template <int D>
std::vector<SampleResult> run_ensemble(const PackingSpec& spec, const ShearRun& run, int samples,
                                       const SampleHooks<D>& hooks);

}  // namespace granrheo::protocol
