// summary.json: the run's parameters and its headline figures, one type for every run
// (`granrheo run` of any protocol, `granrheo model`).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/time.hpp"
#include "integrate/stability.hpp"
#include "io/config.hpp"
#include "protocol/fire.hpp"

namespace granrheo::io {

// The integrator's stability check as summary.json records it, at `step`.
nlohmann::json stability_json(const StabilityCheck& check, Step step);

struct SampleSummary {
  std::uint64_t seed = 0;
  std::string status;  // "completed", "failed"
  std::string error;
  protocol::FireResult preparation;
  double preparation_s = 0.0;
  // The packing file the grains came from (system.packing; "": prepared by FIRE), and whether
  // it held a FIRE result (a LAMMPS data file does not: the FIRE fields are then null).
  std::string packing;
  bool has_relaxation = true;
  Step steps = 0;
  double wall_time_s = 0.0;
  std::int64_t neighbor_builds = 0;
  std::pair<double, double> last_cycle_range;  // S min, max (io::last_cycle_range)
  StabilityCheck stability;                    // before this invocation's first step
  Step stability_step = 0;
  StabilityCheck stability_worst;  // the check closest to its limit, rechecks included
  Step stability_worst_step = 0;
  int stability_checks = 0;
  double stability_time_s = 0.0;
};

struct ModelSummary {
  std::string name;
  std::vector<std::pair<std::string, double>> parameters;
  std::size_t rows = 0;
};

struct RunSummary {
  std::string status;  // "completed", "failed"
  Config config;
  std::optional<ModelSummary> model;  // a `granrheo model` run
  // A DEM run's engine figures (absent for a model run).
  int dimension = 3;
  double box_length = 0.0;
  int threads = 1;
  double wall_time_total_s = 0.0;
  Step resumed_from_step = 0;
  std::vector<SampleSummary> samples;
  Step steps = 0;
  double wall_time_s = 0.0;  // the slowest sample's stepping time, preparation excluded
  double steps_per_s = 0.0;
  double particle_steps_per_s = 0.0;
  std::int64_t neighbor_builds = 0;
  std::pair<double, double> last_cycle_range;  // of the run's own (mean) rows
  nlohmann::json analysis;                     // io::write_rheology

  nlohmann::json to_json() const;
};

// The resolved config as JSON (same keys and sections as config.toml).
nlohmann::json config_to_json(const Config& config);

// Writes `summary` to `path` (pretty-printed), replacing any previous file atomically
// (write_file_atomically); throws OutputError.
void write_json(const std::string& path, const nlohmann::json& summary);

}  // namespace granrheo::io
