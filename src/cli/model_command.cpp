#include "cli/model_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string_view>

#include "analysis/models.hpp"
#include "cli/setup.hpp"
#include "io/config.hpp"
#include "io/durable_file.hpp"
#include "io/rheology_report.hpp"
#include "io/run_directory.hpp"
#include "io/summary.hpp"
#include "io/timeseries.hpp"
#include "io/timeseries_reader.hpp"
#include "protocol/run_driver.hpp"

namespace granrheo::cli {

namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

std::string join(const std::vector<std::string_view>& names) {
  std::string out;
  for (std::string_view name : names) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}

std::string known_models() {
  std::vector<std::string_view> names;
  for (const analysis::ModelEntry& entry : analysis::model_registry()) names.push_back(entry.name);
  return join(names);
}

// `where` (the file key or the --set text) starts the error message. The name is checked here
// rather than by Model::set so that the message can list the valid names.
void check_parameter_name(const analysis::Model& model, const std::string& parameter,
                          const std::string& where) {
  const std::vector<std::string_view> names = model.parameter_names();
  if (std::find(names.begin(), names.end(), parameter) == names.end()) {
    throw io::ConfigError(fmt::format("{}: {} has no parameter '{}' (valid: {})", where,
                                      model.name(), parameter, join(names)));
  }
}

void set_parameter(analysis::Model& model, const std::string& parameter, double value,
                   const std::string& where) {
  check_parameter_name(model, parameter, where);
  // A model that drives a run needs a non-negative modulus and viscosity (a fit may still land
  // on a negative one, which Model::set accepts; this is the user's input).
  if ((parameter == "G" || parameter == "eta" || parameter == "eta_prime") && !(value >= 0.0)) {
    throw io::ConfigError(
        fmt::format("{}: expected a value >= 0 (a modulus or a viscosity), got {}", where, value));
  }
  try {
    model.set(parameter, value);
  } catch (const std::invalid_argument& error) {
    throw io::ConfigError(fmt::format("{}: {}", where, error.what()));
  }
}

std::optional<double> parse_number(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || end != text.data() + text.size()) return {};
  return value;
}

struct Resolved {
  io::Config config;
  analysis::Model model;
};

Resolved resolve(const ModelOptions& options) {
  io::RunConfig file;
  if (options.config_path) file = io::load_run_config(*options.config_path);
  io::Config& config = file.config;
  const std::string source = options.config_path.value_or("");

  // Model: --model, else the config's [model] table. The config's parameters only apply to the
  // model they were written for.
  std::string name;
  std::string name_source = "--model";
  if (options.model) {
    name = *options.model;
  } else if (file.model) {
    name = file.model->name;
    name_source = source + ": model.name";
  } else {
    throw io::ConfigError(fmt::format("--model is required (known: {})", known_models()));
  }
  analysis::Model model;
  try {
    model = analysis::make_model(name);
  } catch (const std::invalid_argument& error) {
    throw io::ConfigError(fmt::format("{}: {}", name_source, error.what()));
  }
  if (file.model && file.model->name == name) {
    for (const auto& [parameter, value] : file.model->parameters) {
      set_parameter(model, parameter, value, fmt::format("{}: model.{}", source, parameter));
    }
  }

  // A config file's output.dir names the run it came from (possibly a DEM run whose
  // timeseries.csv must not be overwritten), so only --out or an explicit --set output.dir
  // choose the directory.
  bool dir_set = false;
  for (const std::string& assignment : options.overrides) {
    const std::size_t eq = assignment.find('=');
    const std::string_view key = trim(std::string_view(assignment).substr(0, eq));
    if (key.substr(0, 6) != "model.") {
      io::apply_override(config, assignment);
      dir_set = dir_set || key == "output.dir";
      continue;
    }
    const std::string where = fmt::format("--set {}", assignment);
    const std::string parameter(key.substr(6));
    const std::optional<double> value =
        eq == std::string::npos ? std::nullopt
                                : parse_number(trim(std::string_view(assignment).substr(eq + 1)));
    if (!value) {
      check_parameter_name(model, parameter, where);  // a wrong name is the likelier mistake
      throw io::ConfigError(fmt::format("{}: expected model.{}=<number>", where, parameter));
    }
    set_parameter(model, parameter, *value, where);
  }
  if (options.output_dir) {
    config.output.dir = *options.output_dir;
  } else if (!dir_set) {
    config.output.dir = fmt::format("runs/model-{}", model.name());
  }
  io::validate(config);
  return {config, model};
}

// The DEM's output rows (protocol/run_driver.cpp): n = 0, every, ... < total_steps, with the
// protocol's columns from the same function (protocol::protocol_row).
io::RunSeries sample_rows(const io::Config& config, const analysis::Model& model) {
  const protocol::ShearRun run = shear_run(config);
  const Step steps = protocol::total_steps(run);
  const Step every = config.output.every;
  io::RunSeries rows;
  analysis::Series& s = rows.series;
  s.protocol = run.strain;
  for (Step n = 0; n < steps; n += every) {
    const protocol::OutputRow row = protocol::protocol_row(run.strain, n, config.integrator.dt);
    s.t.push_back(row.t);
    s.gamma.push_back(row.gamma);
    s.gamma_dot.push_back(row.gamma_dot);
    rows.step.push_back(n);
    rows.transient.push_back(row.transient);
  }
  s.S.assign(s.t.size(), 0.0);  // Series::check wants all four columns before stress() fills S
  s.S = model.stress(s);
  return rows;
}

}  // namespace

int model_command(const ModelOptions& options) {
  auto say = [&](const std::string& line) {
    if (!options.quiet) fmt::print(stderr, "{}\n", line);
  };
  Resolved resolved;
  try {
    resolved = resolve(options);
  } catch (const io::ConfigError& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  }
  io::Config& config = resolved.config;
  const analysis::Model& model = resolved.model;
  if (config.output.every == 0) {
    config.output.every = protocol::auto_output_every(shear_run(config));
  }

  namespace fs = std::filesystem;
  const fs::path dir = config.output.dir;
  if (!create_output_directory(dir.string())) return 2;

  io::ModelTable table{std::string(model.name()), {}};
  std::string described;
  for (const analysis::ParameterInfo& p : model.parameters()) {
    table.parameters.emplace_back(std::string(p.name), p.value);
    described += fmt::format("{}{} = {}", described.empty() ? "" : ", ", p.name, p.value);
  }
  const protocol::ShearRun run = shear_run(config);
  const Step steps = protocol::total_steps(run);
  say(fmt::format("granrheo: {} ({}), {} protocol, {} steps, a row every {} -> {}", model.name(),
                  described, config.shear.protocol, steps, config.output.every, dir.string()));
  try {
    const io::DirectoryLock lock(dir);
    io::write_file_atomically((dir / "config.toml").string(),
                              io::to_toml(config) + "\n" + io::model_table_toml(table));
    const io::RunSeries series = sample_rows(config, model);
    io::write_timeseries((dir / "timeseries.csv").string(), series);
    // The rows as the DEM's analysis reads them: S only, the other columns NaN.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<protocol::OutputRow> rows;
    for (std::size_t i = 0; i < series.size(); ++i) {
      protocol::OutputRow row =
          protocol::protocol_row(run.strain, series.step[i], config.integrator.dt);
      row.stress.shear_stress = series.series.S[i];
      row.stress.shear_stress_elastic = row.stress.shear_stress_dissipative = nan;
      row.stress.shear_stress_kinetic = row.stress.pressure = nan;
      row.stress.contact_number = row.stress.elastic_energy = row.stress.kinetic_energy =
          row.stress.dissipation_rate = nan;
      row.network.contact_number_non_rattlers = nan;
      rows.push_back(row);
    }
    io::RunSummary summary;
    summary.status = "completed";
    summary.config = config;
    summary.model = io::ModelSummary{table.name, table.parameters, series.size()};
    summary.steps = steps;
    summary.last_cycle_range = io::last_cycle_range(run.strain, series.series);
    summary.analysis = io::write_rheology(
        dir, run.strain, static_cast<int>(config.analysis.phase_bins), {{"model", &rows}}, {&rows});
    io::write_json((dir / "summary.json").string(), summary.to_json());
    say(fmt::format("granrheo: S in {} [{:.4g}, {:.4g}]; wrote {}",
                    run.strain.periodic() ? "last cycle" : "measured rows",
                    summary.last_cycle_range.first, summary.last_cycle_range.second,
                    (dir / "timeseries.csv").string()));
  } catch (const io::ConfigError& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  } catch (const std::exception& failure) {
    fmt::print(stderr, "granrheo: error: {}\n", failure.what());
    return 1;
  }
  return 0;
}

}  // namespace granrheo::cli
