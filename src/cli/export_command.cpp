#include "cli/export_command.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>

#include "cli/setup.hpp"
#include "io/config.hpp"
#include "io/lammps_data.hpp"
#include "io/packing_file.hpp"
#include "protocol/preparation.hpp"

namespace granrheo::cli {

namespace {

io::Config resolve_config(const ExportOptions& options) {
  io::Config config =
      options.config_path ? io::load_config_file(*options.config_path) : io::Config{};
  for (const std::string& assignment : options.overrides) io::apply_override(config, assignment);
  io::validate(config);
  return config;
}

template <int D>
void export_dimension(const io::Config& config, const ExportOptions& options) {
  const protocol::PackingSpec spec = packing_spec(config, options.sample);
  const auto start = std::chrono::steady_clock::now();
  // The grains the run would shear: those of system.packing when it is set.
  const protocol::Packing<D> packing = config.system.packing.empty()
                                           ? protocol::prepare_packing<D>(spec)
                                           : io::load_packing<D>(config).packing;
  const double preparation_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string origin = config.system.packing.empty()
                                 ? fmt::format("seed {}", spec.seed)
                                 : fmt::format("from {}", config.system.packing);
  const std::string title =
      fmt::format("granrheo packing, {}D, N = {}, phi = {}, {}, FIRE residual force {:.3g}", D,
                  packing.particles.size(), spec.phi, origin, packing.relaxation.max_force);
  io::write_lammps_data<D>(options.output, packing.particles, packing.box, title);
  if (!options.quiet) {
    fmt::print(stderr,
               "granrheo: wrote {}: {} grains in {}D, box edge {:.6g}, {}; FIRE {} after {} "
               "iterations, residual force {:.2e}, {:.1f} s\n",
               options.output, packing.particles.size(), D, packing.box.length[0], origin,
               packing.relaxation.converged ? "converged" : "stopped",
               packing.relaxation.iterations, packing.relaxation.max_force, preparation_s);
  }
}

}  // namespace

int export_lammps_command(const ExportOptions& options) {
  io::Config config;
  try {
    config = resolve_config(options);
    if (options.sample < 0 || options.sample >= config.ensemble.samples) {
      throw io::ConfigError(fmt::format("--sample: {} is not a sample of an ensemble of {}",
                                        options.sample, config.ensemble.samples));
    }
    // Checked before the preparation, which is long for large packings.
    const std::filesystem::path directory = std::filesystem::absolute(options.output).parent_path();
    if (!std::filesystem::is_directory(directory)) {
      throw io::ConfigError(fmt::format("--out: '{}' is not a directory", directory.string()));
    }
  } catch (const io::ConfigError& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  }
  if (options.threads > 0) omp_set_num_threads(options.threads);
  try {
    if (config.system.dimension == 2) {
      export_dimension<2>(config, options);
    } else {
      export_dimension<3>(config, options);
    }
  } catch (const io::PackingError& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  } catch (const std::invalid_argument& error) {
    // The packing cannot be made from this config (e.g. a box too small for the neighbor list).
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  } catch (const std::exception& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 1;
  }
  return 0;
}

}  // namespace granrheo::cli
