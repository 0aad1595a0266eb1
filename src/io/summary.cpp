#include "io/summary.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <sstream>

#include "io/durable_file.hpp"

namespace granrheo::io {

nlohmann::json stability_json(const StabilityCheck& check, Step step) {
  nlohmann::json out = {{"step", step},
                        {"verdict", check.verdict()},
                        {"contacts", check.spectrum.contacts},
                        {"power_iterations", check.spectrum.iterations},
                        {"eigenvalue_lower_bound", check.spectrum.lower},
                        {"eigenvalue_upper_bound", check.spectrum.upper},
                        {"upper_bound_valid", check.upper_bound_valid},
                        {"eigenvalue_limit", check.eigenvalue_limit},
                        {"damping_dt_lower_bound", check.damping_dt_lower},
                        {"damping_dt_upper_bound", check.damping_dt_upper},
                        {"damping_dt_limit", check.damping_dt_limit},
                        {"damping_dt_limit_one_correction", check.damping_dt_limit_one_correction},
                        {"largest_stable_dt_estimate", check.largest_stable_dt}};
  // Only a frictional law's check has these, so a frictionless summary keeps its bytes. Its
  // verdict is the linearised step's; the scalar limits assume the plain fixed point, which
  // its relaxed corrections are not, so they are left out.
  if (check.frictional) {
    for (const char* key : {"eigenvalue_limit", "damping_dt_limit",
                            "damping_dt_limit_one_correction", "largest_stable_dt_estimate"}) {
      out.erase(key);
    }
    out["frictional_growth_per_step"] = check.frictional_growth;
    out["frictional_stable_corrections"] = check.frictional_stable_corrections;
  }
  return out;
}

namespace {

// +-inf (no rows in the window) as null rather than an invalid JSON number.
nlohmann::json number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nullptr;
}

bool periodic(const Config& config) { return strain_protocol(config.shear).periodic(); }

}  // namespace

nlohmann::json RunSummary::to_json() const {
  nlohmann::json out;
  out["granrheo_version"] = GRANRHEO_VERSION;
  out["status"] = status;
  out["protocol"] = config.shear.protocol;
  out["config"] = config_to_json(config);
  const char* low_key = periodic(config) ? "S_min_last_cycle" : "S_min";
  const char* high_key = periodic(config) ? "S_max_last_cycle" : "S_max";
  if (model) {
    out["model"] = model->name;
    out["parameters"] = nlohmann::json::object();
    for (const auto& [name, value] : model->parameters) out["parameters"][name] = value;
    out["steps"] = steps;
    out["rows"] = model->rows;
  } else {
    out["dimension"] = dimension;
    out["n"] = config.system.n;
    out["box_length"] = box_length;
    out["threads"] = threads;
    out["samples"] = samples.size();
    out["wall_time_total_s"] = wall_time_total_s;
    out["resumed_from_step"] = resumed_from_step;
    std::vector<nlohmann::json> per_sample;
    std::size_t worst = 0;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const SampleSummary& s = samples[k];
      nlohmann::json sample = {
          {"seed", s.seed},
          {"status", s.status},
          {"error", s.error},
          {"preparation",
           {{"iterations", s.preparation.iterations},
            {"max_force", s.preparation.max_force},
            {"converged", s.preparation.converged},
            {"wall_time_s", s.preparation_s}}},
          {"steps", s.steps},
          {"wall_time_s", s.wall_time_s},
          {"neighbor_builds", s.neighbor_builds},
          {high_key, number(s.last_cycle_range.second)},
          {low_key, number(s.last_cycle_range.first)},
          {"stability", stability_json(s.stability, s.stability_step)},
          {"stability_worst", stability_json(s.stability_worst, s.stability_worst_step)},
          {"stability_checks", s.stability_checks},
          {"stability_time_s", s.stability_time_s}};
      if (!s.packing.empty()) sample["preparation"]["packing"] = s.packing;
      if (!s.has_relaxation) {
        for (const char* key : {"iterations", "max_force", "converged"}) {
          sample["preparation"][key] = nullptr;
        }
      }
      per_sample.push_back(sample);
      if (closer_to_limit(s.stability_worst, samples[worst].stability_worst)) worst = k;
    }
    out["sample_results"] = per_sample;
    if (!per_sample.empty()) {
      out["preparation"] = per_sample.front()["preparation"];
      // The sample whose stiffest mode lies closest to (or furthest beyond) the limit: where it
      // started (stability) and over the whole run (stability_worst).
      out["stability"] = per_sample[worst]["stability"];
      out["stability"]["seed"] = samples[worst].seed;
      out["stability_worst"] = per_sample[worst]["stability_worst"];
      out["stability_worst"]["seed"] = samples[worst].seed;
    }
    out["steps"] = steps;
    out["wall_time_s"] = wall_time_s;
    out["steps_per_s"] = steps_per_s;
    out["particle_steps_per_s"] = particle_steps_per_s;
    out["neighbor_builds"] = neighbor_builds;
  }
  out[high_key] = number(last_cycle_range.second);
  out[low_key] = number(last_cycle_range.first);
  if (!analysis.is_null()) out["analysis"] = analysis;
  return out;
}

nlohmann::json config_to_json(const Config& config) {
  // One serialisation path: the resolved TOML, converted by toml++'s JSON formatter.
  const toml::table table = toml::parse(to_toml(config));
  std::ostringstream json;
  json << toml::json_formatter{table};
  return nlohmann::json::parse(json.str());
}

void write_json(const std::string& path, const nlohmann::json& summary) {
  // Atomic, because a sweep takes a point whose summary.json reads back as done: a run killed
  // mid-write must leave the old file or none, never a truncated one.
  write_file_atomically(path, summary.dump(2) + "\n");
}

}  // namespace granrheo::io
