#include "cli/fit_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <stdexcept>

#include "analysis/flow_curve.hpp"
#include "analysis/model_fit.hpp"
#include "io/summary.hpp"
#include "io/timeseries_reader.hpp"

namespace granrheo::cli {

namespace {

// The fit's JSON file (its directory created); 0, or 1 with a one-line error.
int write_fit_json(const std::filesystem::path& output, const nlohmann::json& json, bool quiet) {
  try {
    if (output.has_parent_path()) std::filesystem::create_directories(output.parent_path());
    io::write_json(output.string(), json);
  } catch (const std::exception& failure) {
    fmt::print(stderr, "granrheo: error: {}\n", failure.what());
    return 1;
  }
  if (!quiet) fmt::print(stderr, "granrheo: wrote {}\n", output.string());
  return 0;
}

constexpr const char* kVersion = GRANRHEO_VERSION;

// The one parameter the fit holds fixed rather than fits.
bool is_fixed(const std::string& model, const std::string& parameter) {
  return model == analysis::OtsukiHayakawa::name && parameter == "p";
}

namespace fs = std::filesystem;

// One point of a flow curve: a steady run's time-averaged shear stress at its rate.
struct FlowPoint {
  std::string dir;
  double rate = 0.0;
  double S_mean = 0.0;
  double S_stderr = 0.0;
};

// The number `key` of analysis.flow; null (how summary.json writes NaN) or absent is bad input.
double flow_number(const nlohmann::json& flow, const char* key, const std::string& dir) {
  const auto found = flow.find(key);
  if (found == flow.end() || !found->is_number() || !std::isfinite(found->get<double>())) {
    throw io::ConfigError(fmt::format(
        "{}: analysis.flow.{} of summary.json is not a finite number (too few measured rows?)", dir,
        key));
  }
  return found->get<double>();
}

// The point of one steady run, from summary.json's analysis.flow (io/rheology_report.hpp): the
// block-averaged mean and standard error the run computed, rather than a second estimate from
// timeseries.csv.
FlowPoint read_flow_point(const std::string& dir) {
  if (!fs::is_directory(dir)) {
    throw io::ConfigError(
        fmt::format("{}: {}", dir, fs::exists(dir) ? "not a directory" : "no such directory"));
  }
  const fs::path path = fs::path(dir) / "summary.json";
  std::ifstream in(path);
  if (!in) {
    throw io::ConfigError(fmt::format("{}: no summary.json (not a finished run?)", dir));
  }
  nlohmann::json summary;
  try {
    summary = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& error) {
    throw io::ConfigError(fmt::format("{}: {}", path.string(), error.what()));
  }
  const nlohmann::json* analysis = nullptr;
  if (summary.is_object() && summary.contains("analysis") && summary["analysis"].is_object()) {
    analysis = &summary["analysis"];
  }
  // analysis.protocol, else the summary's own "protocol" (both written by every run).
  std::string protocol;
  for (const nlohmann::json* where :
       std::initializer_list<const nlohmann::json*>{analysis, &summary}) {
    if (protocol.empty() && where != nullptr && where->is_object() && where->contains("protocol") &&
        (*where)["protocol"].is_string()) {
      protocol = (*where)["protocol"].get<std::string>();
    }
  }
  if (!protocol.empty() && protocol != "steady") {
    throw io::ConfigError(fmt::format(
        "{}: shear.protocol is '{}', not 'steady'; --model {} fits steady runs, one point per "
        "run",
        dir, protocol, kHerschelBulkley));
  }
  if (analysis == nullptr || !analysis->contains("flow") || !(*analysis)["flow"].is_object()) {
    throw io::ConfigError(
        fmt::format("{}: summary.json has no analysis.flow (not a completed steady run?)", dir));
  }
  const nlohmann::json& flow = (*analysis)["flow"];
  FlowPoint point;
  point.dir = dir;
  point.rate = flow_number(flow, "rate", dir);
  point.S_mean = flow_number(flow, "S_mean", dir);
  point.S_stderr = flow_number(flow, "S_stderr", dir);
  if (!(point.rate > 0.0)) {
    throw io::ConfigError(
        fmt::format("{}: analysis.flow.rate = {}, expected > 0", dir, point.rate));
  }
  return point;
}

nlohmann::json finite_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

int fit_flow_curve(const FitOptions& options) {
  std::vector<FlowPoint> points;
  analysis::HerschelBulkleyFit fit;
  try {
    if (options.offset) {
      throw io::ConfigError(
          fmt::format("--offset: {} always fits its yield stress S_c, the offset of the flow curve",
                      kHerschelBulkley));
    }
    if (options.exponent && !(*options.exponent > 0.0 && std::isfinite(*options.exponent))) {
      throw io::ConfigError(
          fmt::format("--exponent: expected a finite number > 0, got {}", *options.exponent));
    }
    for (const std::string& dir : options.run_dirs) points.push_back(read_flow_point(dir));
    std::vector<double> rates, stresses, errors;
    for (const FlowPoint& p : points) {
      rates.push_back(p.rate);
      stresses.push_back(p.S_mean);
      errors.push_back(p.S_stderr);
    }
    analysis::HerschelBulkleyOptions fit_options;
    fit_options.fixed_exponent = options.exponent;
    fit = analysis::fit_herschel_bulkley(rates, stresses, errors, fit_options);
  } catch (const io::ConfigError& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  } catch (const std::invalid_argument& error) {  // e.g. some runs with errors, some without
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  }

  const fs::path output = options.output ? fs::path(*options.output)
                                         : fs::path(options.run_dirs.front()) /
                                               fmt::format("fit-{}.json", kHerschelBulkley);
  nlohmann::json json;
  json["granrheo_version"] = kVersion;
  json["model"] = kHerschelBulkley;
  json["runs"] = nlohmann::json::array();
  for (const FlowPoint& p : points) {
    json["runs"].push_back(
        {{"dir", p.dir}, {"rate", p.rate}, {"S_mean", p.S_mean}, {"S_stderr", p.S_stderr}});
  }
  // The same list form as the other models' fits; an error that is not finite is left out.
  const struct {
    const char* name;
    double value, error;
    bool fixed;
  } parameters[] = {{"S_c", fit.S_c, fit.S_c_error, false},
                    {"A", fit.A, fit.A_error, false},
                    {"n", fit.n, fit.n_error, fit.exponent_fixed}};
  json["parameters"] = nlohmann::json::array();
  for (const auto& p : parameters) {
    nlohmann::json entry = {{"name", p.name}, {"value", finite_or_null(p.value)}};
    if (std::isfinite(p.error) && !p.fixed) entry["error"] = p.error;
    entry["fixed"] = p.fixed;
    json["parameters"].push_back(entry);
  }
  json["points"] = fit.points;
  json["distinct_rates"] = fit.distinct_rates;
  json["chi2"] = finite_or_null(fit.chi2);
  json["dof"] = fit.dof;
  json["reduced_chi2"] = finite_or_null(fit.reduced_chi2);
  json["unit_weights"] = fit.unit_weights;
  json["determined"] = fit.determined;
  json["reason"] = fit.reason;

  if (!options.quiet) {
    fmt::print(
        "granrheo fit: {}, S = S_c + A rate^n, to {} steady run{} ({} distinct rate{}), {}\n",
        kHerschelBulkley, fit.points, fit.points == 1 ? "" : "s", fit.distinct_rates,
        fit.distinct_rates == 1 ? "" : "s",
        fit.unit_weights ? "unit weights (every S_stderr is 0; errors from the scatter)"
                         : "weights 1/S_stderr^2");
    fmt::print("  {:<14} {:>16} {:>16}   {}\n", "rate", "S_mean", "S_stderr", "run");
    std::vector<const FlowPoint*> by_rate;
    for (const FlowPoint& p : points) by_rate.push_back(&p);
    std::stable_sort(by_rate.begin(), by_rate.end(),
                     [](const FlowPoint* a, const FlowPoint* b) { return a->rate < b->rate; });
    for (const FlowPoint* p : by_rate) {
      fmt::print("  {:<14.6g} {:>16.9g} {:>16.3g}   {}\n", p->rate, p->S_mean, p->S_stderr, p->dir);
    }
    fmt::print("  {:<14} {:>16}   {}\n", "parameter", "value", "± error");
    for (const auto& p : parameters) {
      if (p.fixed) {
        fmt::print("  {:<14} {:>16.9g}   (fixed)\n", p.name, p.value);
      } else {
        fmt::print("  {:<14} {:>16.9g}   ± {:.3g}\n", p.name, p.value, p.error);
      }
    }
    fmt::print("  {:<14} {:>16.6g}   (chi^2 = {:.6g}, {} degree{} of freedom)\n", "reduced chi^2",
               fit.reduced_chi2, fit.chi2, fit.dof, fit.dof == 1 ? "" : "s");
    fmt::print("  {:<14} {:>16}\n", "points", fit.points);
    if (!fit.determined) fmt::print("  not determined: {}\n", fit.reason);
  }
  if (!fit.determined && !options.quiet) {
    fmt::print(stderr, "granrheo: warning: these points do not determine the fit: {}\n",
               fit.reason);
  }
  return write_fit_json(output, json, options.quiet);
}

}  // namespace

int fit_command(const FitOptions& options) {
  if (options.model == kHerschelBulkley) return fit_flow_curve(options);
  // An unknown name before any file is read, listing the flow-curve fit with the models.
  const auto registry = analysis::model_registry();
  if (std::none_of(registry.begin(), registry.end(), [&](const analysis::ModelEntry& entry) {
        return entry.name == options.model;
      })) {
    std::string known;
    for (const analysis::ModelEntry& entry : registry) known += std::string(entry.name) + ", ";
    fmt::print(stderr, "granrheo: error: --model: unknown model '{}' (known: {}{})\n",
               options.model, known, kHerschelBulkley);
    return 2;
  }
  const double exponent = options.exponent.value_or(kOtsukiHayakawaExponent);
  std::vector<io::RunData> runs;
  std::vector<analysis::Series> series;
  analysis::ModelFit fit;
  try {
    if (!(exponent > 0.0 && std::isfinite(exponent))) {
      throw io::ConfigError(
          fmt::format("--exponent: expected a finite number > 0, got {}", exponent));
    }
    for (const std::string& dir : options.run_dirs) {
      runs.push_back(io::read_run(dir));
      series.push_back(io::steady_rows(runs.back().data));
      if (series.back().size() == 0) {
        throw io::ConfigError(
            fmt::format("{}: every row of timeseries.csv is transient, nothing to fit", dir));
      }
    }
    analysis::FitOptions fit_options;
    fit_options.exponent = exponent;
    fit_options.offset = options.offset;
    fit = analysis::fit_model(options.model, series, fit_options);
  } catch (const io::ConfigError& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  } catch (const std::invalid_argument& error) {  // unknown model, too few samples
    fmt::print(stderr, "granrheo: error: --model: {}\n", error.what());
    return 2;
  }

  const fs::path output = options.output ? fs::path(*options.output)
                                         : fs::path(options.run_dirs.front()) /
                                               fmt::format("fit-{}.json", options.model);
  nlohmann::json json;
  json["granrheo_version"] = kVersion;
  json["model"] = options.model;
  json["runs"] = nlohmann::json::array();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const io::ShearConfig& shear = runs[i].config.config.shear;
    json["runs"].push_back({{"dir", runs[i].dir},
                            {"gamma0", shear.gamma0},
                            {"omega", shear.omega},
                            {"samples", series[i].size()},
                            {"transient_rows_dropped", runs[i].data.size() - series[i].size()}});
  }
  // A list in the model's parameter order (scripts/paper_figures.py reads it so). An error that
  // is not finite (no profile curvature) is left out rather than written as null.
  json["parameters"] = nlohmann::json::array();
  for (const analysis::FittedParameter& p : fit.parameters) {
    nlohmann::json entry = {{"name", p.name}, {"value", p.value}};
    if (std::isfinite(p.error)) entry["error"] = p.error;
    entry["fixed"] = is_fixed(options.model, p.name);
    json["parameters"].push_back(entry);
  }
  json["samples"] = fit.n;
  json["rss"] = fit.rss;
  json["residual_rms"] = fit.residual_rms;
  json["r2"] = fit.r2;
  json["gamma_c_bracket"] = fit.gamma_c_bracket;
  // A yield strain at an end of the searched range is a boundary of the search, not a
  // measurement (e.g. noisy data that a tiny gamma_c fits best); say so rather than let it pass.
  const analysis::FitOptions searched;
  bool at_bound = false;
  for (const analysis::FittedParameter& p : fit.parameters) {
    if (p.name != "gamma_c") continue;
    at_bound = std::abs(std::log(p.value / searched.gamma_c_min)) < 1e-6 ||
               std::abs(std::log(p.value / searched.gamma_c_max)) < 1e-6;
    json["gamma_c_at_search_bound"] = at_bound;
  }

  if (!options.quiet) {
    fmt::print("granrheo fit: {} to {} run{}, {} samples (transient rows left out)\n",
               options.model, runs.size(), runs.size() == 1 ? "" : "s", fit.n);
    fmt::print("  {:<14} {:>16}   {}\n", "parameter", "value", "± error");
    for (const analysis::FittedParameter& p : fit.parameters) {
      if (is_fixed(options.model, p.name)) {
        fmt::print("  {:<14} {:>16.9g}   (fixed)\n", p.name, p.value);
      } else {
        fmt::print("  {:<14} {:>16.9g}   ± {:.3g}\n", p.name, p.value, p.error);
      }
    }
    fmt::print("  {:<14} {:>16.6g}\n", "residual RMS", fit.residual_rms);
    fmt::print("  {:<14} {:>16.9f}\n", "R^2", fit.r2);
  }
  if (at_bound && !options.quiet) {
    fmt::print(stderr,
               "granrheo: warning: gamma_c is at an end of the searched range [{}, {}]; these "
               "data do not determine it\n",
               searched.gamma_c_min, searched.gamma_c_max);
  }
  return write_fit_json(output, json, options.quiet);
}

}  // namespace granrheo::cli
