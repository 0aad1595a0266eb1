#include "protocol/ensemble.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace granrheo::protocol {

template <int D>
std::vector<SampleResult> run_ensemble(const PackingSpec& spec, const ShearRun& run, int samples,
                                       const SampleRowSink& rows,
                                       const SamplePreparedSink& prepared,
                                       const ProgressSink& progress, const SampleFrameSink& frames,
                                       const EnsembleCheckpointing<D>& checkpointing,
                                       const SampleStabilitySink& stability) {
  std::vector<SampleResult> results(static_cast<std::size_t>(samples));
  auto run_sample = [&](int k) {
    SampleResult& result = results[static_cast<std::size_t>(k)];
    PackingSpec sample_spec = spec;
    sample_spec.seed = spec.seed + static_cast<std::uint64_t>(k);
    result.seed = sample_spec.seed;
    if (checkpointing.stop != nullptr && checkpointing.stop->load() != 0) {
      result.started = false;
      result.stats.interrupted = true;
      return;
    }
    try {
      std::optional<ResumedSample<D>> resumed;
      if (checkpointing.resume) resumed = checkpointing.resume(k);
      Packing<D> packing;
      if (resumed) {
        packing = std::move(resumed->packing);
        result.preparation_s = resumed->preparation_s;
        result.rows = std::move(resumed->rows);
      } else {
        const auto start = std::chrono::steady_clock::now();
        packing = prepare_packing<D>(sample_spec);
        result.preparation_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      }
      result.relaxation = packing.relaxation;
      if (prepared) prepared(k, result);
      const Checkpointing<D> hooks =
          checkpointing.hooks ? checkpointing.hooks(k, resumed.has_value()) : Checkpointing<D>{};
      result.stats = run_oscillatory<D>(
          std::move(packing), run,
          [&](const OutputRow& row) {
            result.rows.push_back(row);
            if (rows) rows(k, row);
          },
          k == 0 ? progress : ProgressSink{},
          frames ? FrameSink([&frames, k](const Frame& frame) { frames(k, frame); }) : FrameSink{},
          hooks,
          stability
              ? StabilitySink([&stability, k](const StabilityCheck& check) { stability(k, check); })
              : StabilitySink{});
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

std::vector<OutputRow> ensemble_mean(const std::vector<SampleResult>& samples) {
  std::vector<const SampleResult*> completed;
  for (const SampleResult& sample : samples) {
    if (sample.error.empty() && !sample.stats.interrupted) completed.push_back(&sample);
  }
  if (completed.empty()) return {};
  std::vector<OutputRow> mean = completed.front()->rows;
  const double count = static_cast<double>(completed.size());
  for (std::size_t r = 0; r < mean.size(); ++r) {
    StressSample sum;
    double non_rattler_z = 0.0, rattlers = 0.0;
    for (const SampleResult* sample : completed) {
      const OutputRow& row = sample->rows[r];
      sum.shear_stress += row.stress.shear_stress;
      sum.shear_stress_elastic += row.stress.shear_stress_elastic;
      sum.shear_stress_dissipative += row.stress.shear_stress_dissipative;
      sum.shear_stress_kinetic += row.stress.shear_stress_kinetic;
      sum.pressure += row.stress.pressure;
      sum.elastic_energy += row.stress.elastic_energy;
      sum.kinetic_energy += row.stress.kinetic_energy;
      sum.contact_number += row.stress.contact_number;
      sum.max_overlap_ratio = std::max(sum.max_overlap_ratio, row.stress.max_overlap_ratio);
      non_rattler_z += row.network.contact_number_non_rattlers;
      rattlers += static_cast<double>(row.network.rattlers);
    }
    StressSample& out = mean[r].stress;
    out.shear_stress = sum.shear_stress / count;
    out.shear_stress_elastic = sum.shear_stress_elastic / count;
    out.shear_stress_dissipative = sum.shear_stress_dissipative / count;
    out.shear_stress_kinetic = sum.shear_stress_kinetic / count;
    out.pressure = sum.pressure / count;
    out.elastic_energy = sum.elastic_energy / count;
    out.kinetic_energy = sum.kinetic_energy / count;
    out.contact_number = sum.contact_number / count;
    out.max_overlap_ratio = sum.max_overlap_ratio;
    mean[r].network.contact_number_non_rattlers = non_rattler_z / count;
    mean[r].network.rattlers = static_cast<std::size_t>(std::llround(rattlers / count));
  }
  return mean;
}

template std::vector<SampleResult> run_ensemble<2>(const PackingSpec&, const ShearRun&, int,
                                                   const SampleRowSink&, const SamplePreparedSink&,
                                                   const ProgressSink&, const SampleFrameSink&,
                                                   const EnsembleCheckpointing<2>&,
                                                   const SampleStabilitySink&);
template std::vector<SampleResult> run_ensemble<3>(const PackingSpec&, const ShearRun&, int,
                                                   const SampleRowSink&, const SamplePreparedSink&,
                                                   const ProgressSink&, const SampleFrameSink&,
                                                   const EnsembleCheckpointing<3>&,
                                                   const SampleStabilitySink&);

}  // namespace granrheo::protocol
