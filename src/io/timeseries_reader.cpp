#include "io/timeseries_reader.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "io/timeseries.hpp"

namespace granrheo::io {

namespace {

[[noreturn]] void fail(const std::string& message) { throw ConfigError(message); }

// A number as TOML that reads back as the same double: shortest round-trip digits, with a ".0"
// where fmt would print an integer (TOML would read "2" as an integer).
std::string toml_double(double value) {
  std::string text = fmt::format("{}", value);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";  // 'n': nan, inf
  return text;
}

// The whole of a field as a double (from_chars also reads "nan", "inf"); nullopt if it is not.
std::optional<double> parse_double(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty()) return {};
  return value;
}

std::optional<std::int64_t> parse_integer(std::string_view text) {
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty()) return {};
  return value;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(start, comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

ModelTable read_model_table(const toml::node& node, const std::string& path) {
  const toml::table* table = node.as_table();
  if (table == nullptr) fail(fmt::format("{}: model: expected a table", path));
  ModelTable model;
  bool named = false;
  for (const auto& [key, value] : *table) {
    const std::string name(key.str());
    if (name == "name") {
      const auto text = value.value<std::string>();
      if (!value.is_string() || !text) fail(fmt::format("{}: model.name: expected a string", path));
      model.name = *text;
      named = true;
    } else if (value.is_integer() || value.is_floating_point()) {
      model.parameters.emplace_back(name, *value.value<double>());
    } else {
      fail(fmt::format("{}: model.{}: expected a number", path, name));
    }
  }
  if (!named) fail(fmt::format("{}: model: missing key 'name'", path));
  return model;
}

}  // namespace

RunConfig load_run_config(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  // load_config_file already words every way a file can be missing, unreadable or not TOML;
  // let it report those.
  if (!in || std::filesystem::is_directory(path)) return {load_config_file(path), std::nullopt};
  toml::table document;
  try {
    document = toml::parse(text.str(), path);
  } catch (const toml::parse_error&) {
    return {load_config_file(path), std::nullopt};
  }
  const toml::node* model_node = document.get("model");
  if (model_node == nullptr) return {parse_config(text.str(), path), std::nullopt};
  RunConfig out;
  out.model = read_model_table(*model_node, path);
  document.erase("model");
  // toml++ prints doubles with round-trip digits, so the rest parses to the same Config.
  std::ostringstream rest;
  rest << document;
  out.config = parse_config(rest.str(), path);
  return out;
}

std::string model_table_toml(const ModelTable& model) {
  std::string out = "[model]\n";
  // A basic (double-quoted) string, like the rest of config.toml.
  std::string name;
  for (const char c : model.name) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      name += {'\\', c};
    } else if (u < 0x20 || u == 0x7f) {
      name += fmt::format("\\u{:04X}", u);
    } else {
      name += c;
    }
  }
  out += fmt::format("name = \"{}\"\n", name);
  for (const auto& [key, value] : model.parameters) {
    out += fmt::format("{} = {}\n", key, toml_double(value));
  }
  return out;
}

RunSeries read_timeseries(const std::string& path, const analysis::Protocol& protocol) {
  namespace fs = std::filesystem;
  if (fs::is_directory(path)) fail(fmt::format("{}: is a directory, expected a CSV file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    fail(
        fmt::format("{}: {}", path, fs::exists(path) ? "cannot open for reading" : "no such file"));
  }
  std::string line;
  if (!std::getline(in, line)) fail(fmt::format("{}: empty file, expected a header line", path));
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string_view> header = split(line);
  enum Column { kStep, kT, kTransient, kGamma, kGammaDot, kS, kColumns };
  const std::array<std::string_view, kColumns> kNames{
      timeseries_column("step").name,      timeseries_column("t").name,
      timeseries_column("transient").name, timeseries_column("gamma").name,
      timeseries_column("gamma_dot").name, timeseries_column("S").name};
  std::array<std::size_t, kColumns> index{};
  for (int c = 0; c < kColumns; ++c) {
    std::size_t i = 0;
    while (i < header.size() && header[i] != kNames[c]) ++i;
    if (i == header.size()) {
      fail(fmt::format("{}:1: no column '{}' in the header (not a granrheo timeseries.csv?)", path,
                       kNames[c]));
    }
    index[c] = i;
  }

  RunSeries run;
  run.series.protocol = protocol;
  // gamma is written as protocol.strain(t) to 17 digits; allow for a different rounding only.
  auto strain_tolerance = [&](double gamma) {
    return 1e-9 * std::max(std::abs(gamma), protocol.gamma0()) + 1e-15;
  };
  std::size_t line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;  // e.g. a trailing blank line
    const std::vector<std::string_view> fields = split(line);
    if (fields.size() != header.size()) {
      fail(fmt::format("{}:{}: expected {} fields, got {}", path, line_number, header.size(),
                       fields.size()));
    }
    std::array<double, kColumns> value{};
    for (int c : {kT, kGamma, kGammaDot, kS}) {
      const std::optional<double> v = parse_double(fields[index[c]]);
      if (!v || !std::isfinite(*v)) {
        fail(fmt::format("{}:{}: {}: expected a finite number, got '{}'", path, line_number,
                         kNames[c], fields[index[c]]));
      }
      value[c] = *v;
    }
    const std::optional<std::int64_t> step = parse_integer(fields[index[kStep]]);
    if (!step || *step < 0) {
      fail(fmt::format("{}:{}: step: expected an integer >= 0, got '{}'", path, line_number,
                       fields[index[kStep]]));
    }
    const std::string_view transient = fields[index[kTransient]];
    if (transient != "0" && transient != "1") {
      fail(
          fmt::format("{}:{}: transient: expected 0 or 1, got '{}'", path, line_number, transient));
    }
    if (!run.series.t.empty() && !(value[kT] > run.series.t.back())) {
      fail(fmt::format("{}:{}: t = {} does not increase (previous row: t = {})", path, line_number,
                       value[kT], run.series.t.back()));
    }
    const double expected = protocol.strain(value[kT]);
    if (std::abs(value[kGamma] - expected) > strain_tolerance(expected)) {
      fail(fmt::format(
          "{}:{}: gamma = {} but the {} protocol of config.toml gives {} at t = {}; the files "
          "belong to different runs?",
          path, line_number, value[kGamma], protocol.kind(), expected, value[kT]));
    }
    run.series.t.push_back(value[kT]);
    run.series.gamma.push_back(value[kGamma]);
    run.series.gamma_dot.push_back(value[kGammaDot]);
    run.series.S.push_back(value[kS]);
    run.step.push_back(*step);
    run.transient.push_back(transient == "1");
  }
  if (in.bad()) fail(fmt::format("{}: read error", path));
  if (run.size() == 0) fail(fmt::format("{}: no data rows", path));
  return run;
}

RunData read_run(const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) {
    fail(fmt::format("{}: {}", dir, fs::exists(dir) ? "not a directory" : "no such directory"));
  }
  RunData run;
  run.dir = dir;
  run.config = load_run_config((fs::path(dir) / "config.toml").string());
  run.data = read_timeseries((fs::path(dir) / "timeseries.csv").string(),
                             strain_protocol(run.config.config.shear));
  return run;
}

analysis::Series steady_rows(const RunSeries& run) {
  const analysis::Series& s = run.series;
  analysis::Series out{s.protocol, {}, {}, {}, {}};
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (run.transient[i]) continue;
    out.t.push_back(s.t[i]);
    out.gamma.push_back(s.gamma[i]);
    out.gamma_dot.push_back(s.gamma_dot[i]);
    out.S.push_back(s.S[i]);
  }
  return out;
}

void write_timeseries(const std::string& path, const RunSeries& run) {
  run.series.check();
  if (run.step.size() != run.size() || run.transient.size() != run.size()) {
    throw std::invalid_argument("write_timeseries: step, transient and series differ in length");
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  TimeseriesWriter writer(path);
  for (std::size_t i = 0; i < run.size(); ++i) {
    protocol::OutputRow row;
    row.step = run.step[i];
    row.t = run.series.t[i];
    row.gamma = run.series.gamma[i];
    row.gamma_dot = run.series.gamma_dot[i];
    row.cycle = run.series.protocol.cycle(row.t);
    row.transient = run.transient[i];
    row.stress.shear_stress = run.series.S[i];
    row.stress.shear_stress_elastic = row.stress.shear_stress_dissipative = nan;
    row.stress.shear_stress_kinetic = row.stress.pressure = nan;
    row.stress.contact_number = row.stress.elastic_energy = row.stress.kinetic_energy =
        row.stress.dissipation_rate = nan;
    row.network.contact_number_non_rattlers = nan;
    row.network.rattlers = 0;
    writer.write(row);
  }
  writer.flush();
}

}  // namespace granrheo::io
