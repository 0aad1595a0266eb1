#include "cli/setup.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <system_error>

#include "io/durable_file.hpp"

namespace granrheo::cli {

protocol::ShearRun shear_run(const io::Config& config) {
  protocol::ShearRun run;
  run.strain = io::strain_protocol(config.shear);
  run.dt = config.integrator.dt;
  run.law = contact::make_law(config.contact.law, contact_law_parameters(config.contact));
  run.skin = config.neighbor.skin;
  run.velocity_corrections = static_cast<int>(io::velocity_corrections(config));
  run.output_every = config.output.every;
  run.trajectory_every = config.output.trajectory_every;
  run.checkpoint_every = config.output.checkpoint_every;
  run.checkpoint_interval_s = config.output.checkpoint_interval_s;
  return run;
}

// A single sample below this many grains runs on one thread unless told otherwise: below it a
// second thread slowed whole runs, the step's barriers outweighing the work shared
// (docs/performance.md, "Threads").
constexpr std::int64_t kOneThreadBelowGrains = 3000;

// --threads N if given; else OMP_NUM_THREADS if set; else all cores, or one for a single small
// sample (an ensemble runs one sample per core). The output is the same bits for any choice.
void set_threads(const io::Config& config, int requested) {
  if (requested > 0) {
    omp_set_num_threads(requested);
  } else if (std::getenv("OMP_NUM_THREADS") == nullptr && config.ensemble.samples == 1 &&
             config.system.n < kOneThreadBelowGrains) {
    omp_set_num_threads(1);
  }
}

// The neighbor list needs a box edge of at least two cell widths, 2 * 1.5 (sigma_max + skin)
// along x (VerletList::cell_width); a smaller system is a bad input, reported before any file
// is created.
void check_system_size(const io::Config& config) {
  const protocol::PackingSpec spec = packing_spec(config);
  const double side = protocol::packing_box_side(spec, config.system.dimension);
  double largest = 0.0;
  for (double diameter : spec.diameters) largest = std::max(largest, diameter);
  const double needed = 3.0 * (largest + config.neighbor.skin);
  if (side < needed) {
    throw io::ConfigError(fmt::format(
        "system.n: {} grains at phi = {} fill a box of edge {:.3g}, but the neighbor list needs "
        "an edge of at least {:.3g}; use more grains",
        config.system.n, config.system.phi, side, needed));
  }
  // Lab-frame positions of order the box edge keep about 16 digits: beyond 1e8 diameters the
  // contact geometry (overlaps ~1e-3 of a diameter) would be lost in round-off.
  if (side > 1e8 * largest) {
    throw io::ConfigError(fmt::format(
        "system.phi: {} grains at phi = {:.3g} spread over a box of edge {:.3g}, more than 1e8 "
        "diameters: positions would lose the contact geometry; use a larger phi",
        config.system.n, config.system.phi, side));
  }
}

bool create_output_directory(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code error;
  fs::create_directories(dir, error);
  if (error || !fs::is_directory(dir)) {
    fmt::print(stderr, "granrheo: error: output.dir: cannot create directory '{}': {}\n", dir,
               error ? error.message() : "not a directory");
    return false;
  }
  return true;
}

std::uint64_t estimated_output_bytes(const io::Config& config, const protocol::ShearRun& run) {
  const auto steps = static_cast<double>(protocol::total_steps(run));
  const auto samples = static_cast<double>(config.ensemble.samples);
  const auto grains = static_cast<double>(config.system.n);
  const int dimension = config.system.dimension;
  constexpr double kRowBytes = 400.0;  // 16 fields of up to 24 characters
  const double rows = steps / static_cast<double>(std::max<Step>(1, run.output_every)) + 1.0;
  double bytes = rows * kRowBytes * (samples > 1 ? samples + 1.0 : 1.0);
  if (run.trajectory_every > 0) {
    const double frames = steps / static_cast<double>(run.trajectory_every) + 1.0;
    bytes += frames * (grains * 70.0 + 200.0) * samples;  // "G x y z radius id" per grain
  }
  // Positions, velocities, accelerations, displacements, radius, id, and about 60 list entries
  // of 5 bytes per grain.
  const double checkpoint = grains * (8.0 * (4 * dimension + 1) + 4.0 + 300.0) + 4096.0;
  bytes += 2.0 * checkpoint * samples;
  constexpr double kMax = 1.8e19;
  return static_cast<std::uint64_t>(std::min(bytes, kMax));
}

std::uint64_t estimated_memory_bytes(const io::Config& config, const protocol::ShearRun& run,
                                     int concurrent_samples) {
  // Measured: 395 B per grain in 3D at N = 1e6 (docs/performance.md); 2D needs less. The
  // allowance covers the checkpoint image, which a save holds beside the engine for a moment.
  const double per_grain = config.system.dimension == 3 ? 450.0 : 350.0;
  const auto grains = static_cast<double>(config.system.n);
  const double engine = (per_grain + 300.0) * grains * concurrent_samples;
  const double rows = static_cast<double>(protocol::total_steps(run)) /
                      static_cast<double>(std::max<Step>(1, run.output_every));
  constexpr double kRowBytes = 160.0;  // OutputRow as kept in memory
  const double kept = rows * kRowBytes * static_cast<double>(config.ensemble.samples) * 2.0;
  constexpr double kMax = 1.8e19;
  return static_cast<std::uint64_t>(std::min(engine + kept + 64e6, kMax));
}

namespace {

// The memory this process may use: physical RAM, or the cgroup v2 limit if it is lower.
std::uint64_t available_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGE_SIZE);
  std::uint64_t total = pages > 0 && page_size > 0 ? static_cast<std::uint64_t>(pages) *
                                                         static_cast<std::uint64_t>(page_size)
                                                   : std::numeric_limits<std::uint64_t>::max();
  if (std::FILE* file = std::fopen("/sys/fs/cgroup/memory.max", "r")) {
    unsigned long long limit = 0;
    if (std::fscanf(file, "%llu", &limit) == 1 && limit > 0) {
      total = std::min<std::uint64_t>(total, limit);
    }
    std::fclose(file);
  }
  return total;
}

}  // namespace

void check_memory(const io::Config& config, std::uint64_t needed_bytes) {
  const std::uint64_t available = available_memory();
  if (needed_bytes > available) {
    throw io::ConfigError(fmt::format(
        "system.n: {} grains{} need about {:.1f} GiB of memory, this machine has {:.1f} GiB; use "
        "fewer grains or samples",
        config.system.n,
        config.ensemble.samples > 1 ? fmt::format(" x {} samples", config.ensemble.samples) : "",
        static_cast<double>(needed_bytes) / 1073741824.0,
        static_cast<double>(available) / 1073741824.0));
  }
}

void check_output_space(const std::string& dir, std::uint64_t needed_bytes) {
  constexpr std::uint64_t kMarginBytes = 16u << 20;
  try {
    io::check_writable(dir);
    const std::uint64_t free = io::free_bytes(dir);
    const std::uint64_t needed =
        needed_bytes > std::numeric_limits<std::uint64_t>::max() - kMarginBytes
            ? std::numeric_limits<std::uint64_t>::max()
            : needed_bytes + kMarginBytes;
    if (free < needed) {
      throw io::ConfigError(fmt::format(
          "output.dir: '{}' has {:.1f} MiB free, the run needs about {:.1f} MiB (timeseries, "
          "trajectory, checkpoints, 16 MiB margin); free space or choose another --out",
          dir, static_cast<double>(free) / 1048576.0, static_cast<double>(needed) / 1048576.0));
    }
  } catch (const io::OutputError& error) {
    throw io::ConfigError(fmt::format("output.dir: {}", error.what()));
  }
}

protocol::PackingSpec packing_spec(const io::Config& config, int sample) {
  protocol::PackingSpec spec;
  for (const io::Species& species : io::resolved_species(config.system)) {
    spec.diameters.push_back(species.diameter);
    spec.counts.push_back(species.count);
  }
  spec.phi = config.system.phi;
  spec.seed = config.system.seed + static_cast<std::uint64_t>(sample);
  spec.k = config.contact.k;
  spec.law = config.contact.law;
  spec.skin = config.neighbor.skin;
  spec.fire.force_tolerance = config.preparation.force_tolerance;
  spec.fire.max_iterations = config.preparation.max_iterations;
  return spec;
}

}  // namespace granrheo::cli
