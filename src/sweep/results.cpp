#include "sweep/results.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "io/durable_file.hpp"
#include "sweep/sweep_file.hpp"

namespace granrheo::sweep {

namespace fs = std::filesystem;

namespace {

std::optional<nlohmann::json> read_json(const fs::path& path) {
  std::error_code ignored;
  if (!fs::is_regular_file(path, ignored)) return std::nullopt;
  std::ifstream in(path);
  nlohmann::json value = nlohmann::json::parse(in, nullptr, false);
  if (value.is_discarded()) return std::nullopt;
  return value;
}

// A result of a point's summary.json: the first of its JSON pointers that holds a number.
struct ResultColumn {
  const char* name;
  std::vector<const char*> pointers;
  bool per_sample_error = false;  // a point's own error bar: not averaged in summary.csv
  bool timing = false;            // the machine's speed, not the physics: not in summary.csv
};

// One table for every protocol (docs/sweeps.md lists them); a sweep's tables keep the columns
// that some point has.
const std::vector<ResultColumn>& result_columns() {
  static const std::vector<ResultColumn> columns = {
      {"S_max", {"/S_max_last_cycle", "/S_max"}},
      {"S_min", {"/S_min_last_cycle", "/S_min"}},
      {"G_storage", {"/analysis/ensemble/G_storage"}},
      {"G_loss", {"/analysis/ensemble/G_loss"}},
      {"tan_delta", {"/analysis/ensemble/tan_delta"}},
      {"I3_I1", {"/analysis/ensemble/I3_I1"}},
      {"plastic_ratio", {"/analysis/ensemble/plastic_ratio"}},
      {"energy_per_cycle", {"/analysis/ensemble/energy_per_cycle"}},
      {"S_mean", {"/analysis/flow/S_mean", "/analysis/rest/S_mean"}},
      {"S_stderr", {"/analysis/flow/S_stderr", "/analysis/rest/S_stderr"}, true},
      {"P_mean", {"/analysis/flow/P_mean", "/analysis/rest/P_mean"}},
      {"P_stderr", {"/analysis/flow/P_stderr", "/analysis/rest/P_stderr"}, true},
      {"Z_mean", {"/analysis/flow/Z_mean", "/analysis/rest/Z_mean"}},
      {"Z_nr_mean", {"/analysis/flow/Z_nr_mean", "/analysis/rest/Z_nr_mean"}},
      {"G_end_ramp", {"/analysis/relaxation/G_end_ramp"}},
      {"S_residual", {"/analysis/relaxation/S_residual"}},
      {"S_residual_stderr", {"/analysis/relaxation/S_residual_stderr"}, true},
      {"t_half", {"/analysis/relaxation/t_half"}},
      {"steps_per_s", {"/steps_per_s"}, false, true},
      {"wall_time_s", {"/wall_time_s"}, false, true},
  };
  return columns;
}

std::optional<double> result_of(const nlohmann::json& summary, const ResultColumn& column) {
  for (const char* pointer : column.pointers) {
    const nlohmann::json::json_pointer at(pointer);
    if (summary.contains(at) && summary[at].is_number()) {
      const double value = summary[at].get<double>();
      if (std::isfinite(value)) return value;
    }
  }
  return std::nullopt;
}

std::string number_text(std::optional<double> value) {
  return value ? fmt::format("{}", *value) : std::string();
}

// An axis value as points.csv writes it.
std::string axis_value(const nlohmann::json& axis, int v) {
  const auto i = static_cast<std::size_t>(v);
  if (axis.contains("texts")) return axis["texts"][i].get<std::string>();
  // A description without texts: the numbers, or the literals.
  const nlohmann::json& number = axis["numbers"][i];
  return number.is_number() ? fmt::format("{}", number.get<double>())
                            : axis["values"][i].get<std::string>();
}

}  // namespace

const char* status_name(Status status) {
  switch (status) {
    case Status::interrupted:
      return "interrupted";
    case Status::failed:
      return "failed";
    case Status::done:
      return "done";
    case Status::pending:
      break;
  }
  return "pending";
}

fs::path point_path(const fs::path& dir, const std::string& name) { return dir / "points" / name; }
fs::path log_path(const fs::path& dir, const std::string& name) {
  return dir / "logs" / (name + ".log");
}
fs::path failure_path(const fs::path& dir, const std::string& name) {
  return dir / "logs" / (name + ".failed");
}

Outcome point_outcome(const fs::path& dir, const std::string& name) {
  Outcome outcome;
  const fs::path run = point_path(dir, name);
  const std::optional<nlohmann::json> summary = read_json(run / "summary.json");
  const std::string run_status =
      summary && summary->is_object() ? summary->value("status", std::string()) : std::string();
  if (run_status == "completed") {
    outcome.status = Status::done;
    return outcome;
  }
  if (const std::optional<nlohmann::json> failure = read_json(failure_path(dir, name));
      failure && failure->is_object()) {
    outcome.status = Status::failed;
    outcome.exit_code = failure->value("exit_code", 1);
    outcome.reason = failure->value("reason", std::string());
    return outcome;
  }
  if (run_status == "failed") {
    // The run ended on its own with a failed sample (a blow-up), under a scheduler that kept no
    // record: its summary says why.
    outcome.status = Status::failed;
    outcome.exit_code = 1;
    for (const auto& sample : summary->value("samples", nlohmann::json::array())) {
      const std::string error = sample.value("error", std::string());
      if (!error.empty()) {
        outcome.reason = error;
        break;
      }
    }
    return outcome;
  }
  std::error_code ignored;
  outcome.status = fs::exists(run / "config.toml", ignored) ? Status::interrupted : Status::pending;
  return outcome;
}

void record_failure(const fs::path& dir, const std::string& name, int exit_code,
                    const std::string& reason) {
  fs::create_directories(dir / "logs");
  const nlohmann::json record = {{"exit_code", exit_code}, {"reason", reason}};
  io::write_file_atomically(failure_path(dir, name).string(), record.dump(2) + "\n");
}

void clear_failure(const fs::path& dir, const std::string& name) {
  std::error_code ignored;
  fs::remove(failure_path(dir, name), ignored);
}

std::string last_error_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  std::string last;
  std::string last_error;
  while (std::getline(in, line)) {
    // Progress lines end in '\r' updates; keep what follows the last one.
    if (const auto cr = line.rfind('\r'); cr != std::string::npos) line = line.substr(cr + 1);
    if (line.empty()) continue;
    if (line.rfind(kAttemptMarker, 0) == 0) {
      last.clear();
      last_error.clear();
      continue;
    }
    last = line;
    if (line.find("error:") != std::string::npos) last_error = line;
  }
  std::string chosen = last_error.empty() ? last : last_error;
  // The reason alone, without the program's prefix.
  for (const char* prefix : {"granrheo: error: ", "granrheo: "}) {
    if (chosen.rfind(prefix, 0) == 0) {
      chosen = chosen.substr(std::string_view(prefix).size());
      break;
    }
  }
  return chosen;
}

nlohmann::json read_description(const fs::path& dir) {
  const fs::path path = dir / "sweep.json";
  const std::optional<nlohmann::json> description = read_json(path);
  if (!description || !description->is_object() || !description->contains("points") ||
      !description->contains("axes")) {
    throw std::runtime_error(fmt::format(
        "{}: no sweep here (sweep.json missing or unreadable); run granrheo sweep first",
        path.string()));
  }
  return *description;
}

Collected collect(const fs::path& dir) {
  const nlohmann::json description = read_description(dir);
  const nlohmann::json& axes = description["axes"];
  const nlohmann::json& points = description["points"];
  const auto& columns = result_columns();

  struct Row {
    const nlohmann::json* point;
    Outcome outcome;
    std::vector<std::optional<double>> results;
  };
  std::vector<Row> rows;
  std::vector<bool> present(columns.size(), false);
  Collected collected;
  for (const nlohmann::json& point : points) {
    Row row{&point, point_outcome(dir, point["name"].get<std::string>()), {}};
    row.results.resize(columns.size());
    if (row.outcome.status == Status::done) {
      if (const auto summary =
              read_json(point_path(dir, point["name"].get<std::string>()) / "summary.json")) {
        for (std::size_t c = 0; c < columns.size(); ++c) {
          row.results[c] = result_of(*summary, columns[c]);
          if (row.results[c]) present[c] = true;
        }
      }
    }
    ++collected.points;
    switch (row.outcome.status) {
      case Status::done:
        ++collected.done;
        break;
      case Status::failed:
        ++collected.failed;
        collected.failed_names.push_back(point["name"].get<std::string>());
        break;
      default:
        ++collected.unfinished;
    }
    rows.push_back(std::move(row));
  }

  std::string axis_header;
  for (const auto& axis : axes) {
    axis_header += ',';
    axis_header += csv_field(axis["key"].get<std::string>());
  }
  auto axis_fields = [&](const nlohmann::json& point) {
    std::string out;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      out += ',';
      out += csv_field(axis_value(axes[a], point["values"][a].get<int>()));
    }
    return out;
  };

  std::string table = "index,name,sample,seed" + axis_header + ",status,exit_code,reason";
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (present[c]) table += fmt::format(",{}", columns[c].name);
  }
  table += "\n";
  for (const Row& row : rows) {
    const nlohmann::json& point = *row.point;
    table += fmt::format("{},{},{},{}", point["index"].get<int>(),
                         csv_field(point["name"].get<std::string>()), point["sample"].get<int>(),
                         point["seed"].get<std::uint64_t>());
    table += axis_fields(point);
    table += fmt::format(",{},{},{}", status_name(row.outcome.status), row.outcome.exit_code,
                         csv_field(row.outcome.reason));
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (!present[c]) continue;
      table += ',';
      table += number_text(row.results[c]);
    }
    table += "\n";
  }
  io::write_file_atomically((dir / "sweep.csv").string(), table);

  // summary.csv: the samples of each combination, their mean and its standard error.
  std::string summary = "combination" + axis_header + ",samples,done,failed";
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (!present[c] || columns[c].per_sample_error || columns[c].timing) continue;
    summary += fmt::format(",{0},{0}_sem", columns[c].name);
  }
  summary += "\n";
  std::size_t first = 0;
  while (first < rows.size()) {
    const int combination = (*rows[first].point)["combination"].get<int>();
    std::size_t last = first;
    while (last < rows.size() && (*rows[last].point)["combination"].get<int>() == combination) {
      ++last;
    }
    int done = 0;
    int failed = 0;
    for (std::size_t r = first; r < last; ++r) {
      done += rows[r].outcome.status == Status::done;
      failed += rows[r].outcome.status == Status::failed;
    }
    summary += fmt::format("{}{},{},{},{}", combination, axis_fields(*rows[first].point),
                           last - first, done, failed);
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (!present[c] || columns[c].per_sample_error || columns[c].timing) continue;
      std::vector<double> values;
      for (std::size_t r = first; r < last; ++r) {
        if (rows[r].results[c]) values.push_back(*rows[r].results[c]);
      }
      std::optional<double> mean;
      std::optional<double> sem;
      if (!values.empty()) {
        double sum = 0.0;
        for (double v : values) sum += v;
        mean = sum / static_cast<double>(values.size());
        if (values.size() > 1) {
          double squares = 0.0;
          for (double v : values) squares += (v - *mean) * (v - *mean);
          const double n = static_cast<double>(values.size());
          sem = std::sqrt(squares / (n - 1.0) / n);
        }
      }
      summary += fmt::format(",{},{}", number_text(mean), number_text(sem));
    }
    summary += "\n";
    first = last;
  }
  io::write_file_atomically((dir / "summary.csv").string(), summary);
  return collected;
}

}  // namespace granrheo::sweep
