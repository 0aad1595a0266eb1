#include "protocol/ensemble.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>

#include "protocol/duties.hpp"

namespace granrheo::protocol {

template <int D>
std::vector<SampleResult> run_ensemble(const PackingSpec& spec, const ShearRun& run, int samples,
                                       const SampleHooks<D>& hooks) {
  std::vector<SampleResult> results(static_cast<std::size_t>(samples));
  auto stopped = [&] { return hooks.stop != nullptr && hooks.stop->load() != 0; };
  auto run_sample = [&](int k) {
    SampleResult& result = results[static_cast<std::size_t>(k)];
    PackingSpec sample_spec = spec;
    sample_spec.seed = spec.seed + static_cast<std::uint64_t>(k);
    sample_spec.fire.stop = hooks.stop;
    result.seed = sample_spec.seed;
    auto not_started = [&] {
      result.started = false;
      result.stats.interrupted = true;
    };
    if (stopped()) return not_started();
    try {
      std::optional<ResumedSample<D>> resumed;
      if (hooks.resume) resumed = hooks.resume(k);
      Packing<D> packing;
      Restore<D> restore;
      if (resumed) {
        packing = std::move(resumed->packing);
        result.preparation_s = resumed->preparation_s;
        result.rows = std::move(resumed->rows);
        restore = std::move(resumed->restore);
      } else {
        const auto start = std::chrono::steady_clock::now();
        std::optional<Packing<D>> given;
        if (hooks.packing) given = hooks.packing(k);
        packing = given ? std::move(*given) : prepare_packing<D>(sample_spec);
        result.preparation_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (packing.relaxation.interrupted) {
          result.relaxation = packing.relaxation;
          return not_started();
        }
      }
      result.relaxation = packing.relaxation;
      result.has_relaxation = packing.has_relaxation;
      if (hooks.prepared) hooks.prepared(k, result);
      RunDuties<D> duties = hooks.duties ? hooks.duties(k) : RunDuties<D>{};
      duties.push_back(std::make_unique<RowSink<D>>(
          [&result](const OutputRow& row) { result.rows.push_back(row); }));
      result.stats = run_shear<D>(std::move(packing), run, duties, hooks.stop, restore);
    } catch (const std::exception& error) {
      result.error = error.what();
    }
  };
  if (samples == 1) {
    run_sample(0);  // one sample: the threads go to its pair loop
  } else {
    // One sample per thread; the engine's own parallel loops then run on that one thread
    // (nested regions are inactive), which keeps each sample's bits thread-count independent.
    const int threads = std::min(samples, omp_get_max_threads());
    omp_set_max_active_levels(1);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int k = 0; k < samples; ++k) run_sample(k);
  }
  return results;
}

template std::vector<SampleResult> run_ensemble<2>(const PackingSpec&, const ShearRun&, int,
                                                   const SampleHooks<2>&);
template std::vector<SampleResult> run_ensemble<3>(const PackingSpec&, const ShearRun&, int,
                                                   const SampleHooks<3>&);

}  // namespace granrheo::protocol
