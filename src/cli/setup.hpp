// What the subcommands share: the protocol described by a config, and the output directory.
#pragma once

#include <cstdint>
#include <string>

#include "io/config.hpp"
#include "protocol/preparation.hpp"
#include "protocol/shear_run.hpp"

namespace granrheo::cli {

// The shear protocol, integrator and output intervals of a config.
protocol::ShearRun shear_run(const io::Config& config);

// The packing of a config: species, phi, seed, contact stiffness, skin and FIRE settings.
// Sample k of an ensemble is prepared with seed + k (protocol::run_ensemble), which `sample`
// applies here, so that `granrheo export-lammps --sample k` writes the grains a run shears.
protocol::PackingSpec packing_spec(const io::Config& config, int sample = 0);

// --threads N if given; else OMP_NUM_THREADS if set; else all cores, or one for a single small
// sample. The output is the same bits for any choice.
void set_threads(const io::Config& config, int requested);

// Throws io::ConfigError naming system.n unless the config's box is wide enough for the
// neighbor list (two cell widths along x) and narrow enough for the contact geometry to
// survive round-off.
void check_system_size(const io::Config& config);

// Creates `dir` (and its parents); on failure prints the one-line error naming output.dir and
// returns false.
bool create_output_directory(const std::string& dir);

// An upper estimate of what a run writes: timeseries rows (per sample, and the ensemble mean),
// trajectory frames, two checkpoints per sample (the current one and its replacement).
std::uint64_t estimated_output_bytes(const io::Config& config, const protocol::ShearRun& run);

// An estimate of the memory a run needs: the engine's bytes per grain (docs/performance.md) for
// every sample that runs at once, and the rows every sample keeps for the ensemble analysis.
std::uint64_t estimated_memory_bytes(const io::Config& config, const protocol::ShearRun& run,
                                     int concurrent_samples);

// Throws io::ConfigError naming system.n unless the machine's memory (physical RAM, or a
// smaller cgroup limit) can hold `needed_bytes`.
void check_memory(const io::Config& config, std::uint64_t needed_bytes);

// Throws io::ConfigError naming output.dir unless `dir` can be written and its file system has
// room for `needed_bytes` plus a margin.
void check_output_space(const std::string& dir, std::uint64_t needed_bytes);

}  // namespace granrheo::cli
