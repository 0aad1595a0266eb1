#include "cli/compress_command.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "cli/setup.hpp"
#include "cli/signals.hpp"
#include "io/durable_file.hpp"
#include "io/run_directory.hpp"
#include "protocol/compression.hpp"
#include "protocol/preparation.hpp"

namespace granrheo::cli {

namespace {

namespace fs = std::filesystem;

// compression.csv's columns, the one list that makes its header and its rows.
struct CompressionColumn {
  std::string_view name;
  bool integer;
  double (*get)(const protocol::CompressionRow&, double grains);
};

constexpr std::array kCompressionColumns{
    CompressionColumn{
        "step", true,
        [](const protocol::CompressionRow& r, double) { return static_cast<double>(r.step); }},
    CompressionColumn{"t", false, [](const protocol::CompressionRow& r, double) { return r.t; }},
    CompressionColumn{"phi", false,
                      [](const protocol::CompressionRow& r, double) { return r.phi; }},
    CompressionColumn{
        "compressing", true,
        [](const protocol::CompressionRow& r, double) { return r.compressing ? 1.0 : 0.0; }},
    CompressionColumn{"P", false,
                      [](const protocol::CompressionRow& r, double) { return r.stress.pressure; }},
    CompressionColumn{"E_kin_per_grain", false,
                      [](const protocol::CompressionRow& r, double grains) {
                        return r.stress.kinetic_energy / grains;
                      }},
    CompressionColumn{"E_el_per_grain", false,
                      [](const protocol::CompressionRow& r, double grains) {
                        return r.stress.elastic_energy / grains;
                      }},
    CompressionColumn{
        "Z", false,
        [](const protocol::CompressionRow& r, double) { return r.stress.contact_number; }},
    CompressionColumn{"Z_nr", false,
                      [](const protocol::CompressionRow& r, double) {
                        return r.network.contact_number_non_rattlers;
                      }},
    CompressionColumn{"rattlers", true,
                      [](const protocol::CompressionRow& r, double) {
                        return static_cast<double>(r.network.rattlers);
                      }},
    CompressionColumn{
        "sliding", false,
        [](const protocol::CompressionRow& r, double) { return r.stress.sliding_fraction; }},
};

std::string compression_header() {
  std::string header;
  for (const CompressionColumn& column : kCompressionColumns) {
    if (!header.empty()) header += ',';
    header += column.name;
  }
  return header + "\n";
}

std::string compression_line(const protocol::CompressionRow& row, double grains) {
  std::string text;
  for (const CompressionColumn& column : kCompressionColumns) {
    if (!text.empty()) text += ',';
    const double value = column.get(row, grains);
    if (column.integer) {
      fmt::format_to(std::back_inserter(text), "{}", static_cast<std::int64_t>(value));
    } else {
      fmt::format_to(std::back_inserter(text), "{:.17g}", value);
    }
  }
  return text + "\n";
}

// The options that do not need the config; checked first, so that a bad --start-phi is named
// as such and not as the system.phi it becomes.
void validate_options(const CompressOptions& options) {
  const protocol::CompressionOptions& c = options.compression;
  if (!(options.start_phi > 0.0 && options.start_phi < 1.0)) {
    throw io::ConfigError(
        fmt::format("--start-phi: expected 0 < phi < 1, got {}", options.start_phi));
  }
  if (!(c.max_phi > options.start_phi && c.max_phi <= 1.5)) {
    throw io::ConfigError(fmt::format(
        "--max-phi: expected a packing fraction above --start-phi ({}) and at most 1.5, got {}",
        options.start_phi, c.max_phi));
  }
  if (!(c.rate > 0.0 && std::isfinite(c.rate))) {
    throw io::ConfigError(fmt::format("--rate: expected a rate > 0, got {}", c.rate));
  }
  if (!(c.drag >= 0.0 && std::isfinite(c.drag))) {
    throw io::ConfigError(fmt::format("--drag: expected a drag >= 0, got {}", c.drag));
  }
  if (!(c.target_pressure > 0.0 && std::isfinite(c.target_pressure))) {
    throw io::ConfigError(
        fmt::format("--pressure: expected a pressure > 0, got {}", c.target_pressure));
  }
  if (!(c.kinetic_tolerance > 0.0 && std::isfinite(c.kinetic_tolerance))) {
    throw io::ConfigError(
        fmt::format("--kinetic-tolerance: expected a tolerance > 0, got {}", c.kinetic_tolerance));
  }
  if (c.observe_every < 1) {
    throw io::ConfigError(
        fmt::format("--observe-every: expected at least 1 step, got {}", c.observe_every));
  }
  if (c.max_steps < 1) {
    throw io::ConfigError(fmt::format("--max-steps: expected at least 1, got {}", c.max_steps));
  }
  for (const std::string& assignment : options.overrides) {
    // The key as apply_override reads it: up to '=', without surrounding spaces.
    const std::string key = assignment.substr(0, assignment.find('='));
    const auto first = key.find_first_not_of(" \t");
    const auto last = key.find_last_not_of(" \t");
    if (first != std::string::npos && key.substr(first, last - first + 1) == "system.phi") {
      throw io::ConfigError("system.phi: compress starts at --start-phi and ends where it jams");
    }
  }
}

// What compress needs of the config beyond io::validate.
void validate_for_compression(const io::Config& config) {
  if (!config.system.packing.empty()) {
    throw io::ConfigError("system.packing: compress prepares its own packing; leave it unset");
  }
  if (config.ensemble.samples != 1) {
    throw io::ConfigError(
        "ensemble.samples: compress jams one packing; run one compress per seed (system.seed)");
  }
}

// summary.json's "final" block: the last row, by the same column list as compression.csv.
nlohmann::json state_json(const protocol::CompressionRow& row, double grains) {
  nlohmann::json state = nlohmann::json::object();
  for (const CompressionColumn& column : kCompressionColumns) {
    const double value = column.get(row, grains);
    if (column.integer) {
      state[std::string(column.name)] = static_cast<std::int64_t>(value);
    } else {
      state[std::string(column.name)] = value;
    }
  }
  return state;
}

template <int D>
protocol::CompressionResult compress_and_write(const io::Config& config,
                                               const CompressOptions& options, const fs::path& dir,
                                               nlohmann::json& summary) {
  const protocol::PackingSpec spec = packing_spec(config);
  const auto start = std::chrono::steady_clock::now();
  protocol::Packing<D> packing = protocol::prepare_packing<D>(spec);
  const double preparation_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary["preparation"] = {{"fire_converged", packing.relaxation.converged},
                            {"fire_iterations", packing.relaxation.iterations},
                            {"max_force", packing.relaxation.max_force},
                            {"wall_time_s", preparation_s}};
  const protocol::ShearRun run = shear_run(config);
  protocol::Simulation<D> simulation(std::move(packing.particles),
                                     LeesEdwards<D>::periodic(packing.box), run.law, run.dt,
                                     run.skin, run.velocity_corrections);
  const auto grains = static_cast<double>(simulation.particles.size());
  io::AppendOnlyFile table((dir / "compression.csv").string());
  table.append(compression_header());
  const auto compression_start = std::chrono::steady_clock::now();
  const protocol::CompressionResult result = protocol::compress_to_pressure<D>(
      simulation, config.system.phi, options.compression,
      [&](const protocol::CompressionRow& row) { table.append(compression_line(row, grains)); });
  table.sync();
  summary["wall_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - compression_start).count();
  summary["neighbor_builds"] = simulation.list.builds();
  return result;
}

}  // namespace

int compress_command(const CompressOptions& options) {
  io::Config config;
  try {
    validate_options(options);
    config = options.config_path ? io::load_config_file(*options.config_path) : io::Config{};
    for (const std::string& assignment : options.overrides) {
      io::apply_override(config, assignment);
    }
    // The grains start at start_phi: that is the packing the config describes.
    config.system.phi = options.start_phi;
    config.output.dir = options.output;
    io::validate(config);
    validate_for_compression(config);
    // The box is largest at the start and smallest at the largest phi the compression may reach.
    check_system_size(config);
    io::Config densest = config;
    densest.system.phi = options.compression.max_phi;
    check_system_size(densest);
    if (options.output.empty()) throw io::ConfigError("--out: a run directory is required");
  } catch (const io::ConfigError& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  }
  if (!create_output_directory(options.output)) return 1;
  const fs::path dir(options.output);
  set_threads(config, options.threads);
  install_stop_handlers();
  CompressOptions resolved = options;
  resolved.compression.stop = &stop_signal();
  try {
    const io::DirectoryLock lock(dir);
    for (const char* name : {"compression.csv", "summary.json", "config.toml"}) {
      if (fs::exists(dir / name) && !options.overwrite) {
        throw io::ConfigError(fmt::format(
            "output.dir: '{}' holds {} of an earlier run; pass --overwrite to replace it",
            dir.string(), name));
      }
    }
    // An overwritten compression leaves nothing of the old one that could pass for its result.
    for (const char* name : {"summary.json", "compression.csv"}) fs::remove(dir / name);
    io::write_file_atomically((dir / "config.toml").string(), io::to_toml(config));
    const protocol::CompressionOptions& c = resolved.compression;
    nlohmann::json summary = {{"start_phi", options.start_phi},
                              {"rate", c.rate},
                              {"drag", c.drag},
                              {"target_pressure", c.target_pressure},
                              {"kinetic_tolerance", c.kinetic_tolerance},
                              {"observe_every", c.observe_every},
                              {"max_phi", c.max_phi},
                              {"max_steps", c.max_steps}};
    const protocol::CompressionResult result =
        config.system.dimension == 2 ? compress_and_write<2>(config, resolved, dir, summary)
                                     : compress_and_write<3>(config, resolved, dir, summary);
    const auto grains = static_cast<double>(config.system.n);
    summary["outcome"] = protocol::outcome_name(result.outcome);
    summary["steps"] = result.steps;
    summary["relaxations"] = result.relaxations;
    summary["final"] = state_json(result.last, grains);
    io::write_file_atomically((dir / "summary.json").string(), summary.dump(2) + "\n");
    if (!options.quiet) {
      fmt::print(stderr,
                 "granrheo: {} after {} steps ({} pauses, {:.1f} s): phi = {:.6f}, P = {:.3e}, "
                 "Z = {:.3f}, Z_nr = {:.3f}, {} rattlers; wrote {}\n",
                 protocol::outcome_name(result.outcome), result.steps, result.relaxations,
                 summary["wall_time_s"].get<double>(), result.last.phi, result.last.stress.pressure,
                 result.last.stress.contact_number, result.last.network.contact_number_non_rattlers,
                 result.last.network.rattlers, dir.string());
    }
    switch (result.outcome) {
      case protocol::CompressionOutcome::jammed:
        return 0;
      case protocol::CompressionOutcome::interrupted:
        return stop_exit_code(stop_signal().load());
      default:
        return 1;
    }
  } catch (const io::ConfigError& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  } catch (const std::exception& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 1;
  }
}

}  // namespace granrheo::cli
