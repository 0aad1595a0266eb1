#include "cli/prepare_command.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>

#include "cli/setup.hpp"
#include "io/durable_file.hpp"
#include "io/packing_file.hpp"
#include "protocol/preparation.hpp"

namespace granrheo::cli {

namespace {

template <int D>
protocol::FireResult prepare_and_write(const io::Config& config, const std::string& file,
                                       int sample, const std::atomic<int>* stop) {
  protocol::PackingSpec spec = packing_spec(config, sample);
  spec.fire.stop = stop;
  const protocol::Packing<D> packing = protocol::prepare_packing<D>(spec);
  if (packing.relaxation.interrupted) {
    throw std::runtime_error("the preparation was stopped: nothing written");
  }
  io::write_packing_file<D>(file, packing, spec);
  return packing.relaxation;
}

}  // namespace

protocol::FireResult write_prepared_packing(const io::Config& config, const std::string& file,
                                            int sample, const std::atomic<int>* stop) {
  return config.system.dimension == 2 ? prepare_and_write<2>(config, file, sample, stop)
                                      : prepare_and_write<3>(config, file, sample, stop);
}

int prepare_command(const PrepareOptions& options) {
  io::Config config;
  try {
    config = options.config_path ? io::load_config_file(*options.config_path) : io::Config{};
    for (const std::string& assignment : options.overrides) {
      io::apply_override(config, assignment);
    }
    io::validate(config);
    if (options.sample < 0 || options.sample >= config.ensemble.samples) {
      throw io::ConfigError(fmt::format("--sample: {} is not a sample of an ensemble of {}",
                                        options.sample, config.ensemble.samples));
    }
    if (options.output.empty()) throw io::ConfigError("--out: a packing file is required");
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
    const auto start = std::chrono::steady_clock::now();
    const protocol::FireResult result =
        write_prepared_packing(config, options.output, options.sample);
    const double preparation_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!options.quiet) {
      fmt::print(stderr,
                 "granrheo: wrote {}: {} grains in {}D at phi = {}, seed {}; FIRE {} after {} "
                 "iterations, residual force {:.2e}, {:.1f} s\n",
                 options.output, config.system.n, config.system.dimension, config.system.phi,
                 config.system.seed + static_cast<std::uint64_t>(options.sample),
                 result.converged ? "converged" : "stopped", result.iterations, result.max_force,
                 preparation_s);
    }
  } catch (const std::invalid_argument& error) {
    // The packing cannot be made from this config (e.g. a box too small for the neighbor list).
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  } catch (const io::OutputError& error) {
    fmt::print(stderr, "granrheo: error: --out: {}\n", error.what());
    return 1;
  } catch (const std::exception& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 1;
  }
  return 0;
}

}  // namespace granrheo::cli
