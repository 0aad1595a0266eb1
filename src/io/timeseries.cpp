#include "io/timeseries.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace granrheo::io {

std::string timeseries_header(bool frictional) {
  std::string header;
  for_each_column(frictional, [&](const TimeseriesColumn& column) {
    if (!header.empty()) header += ',';
    header += column.name;
  });
  return header;
}

const TimeseriesColumn& timeseries_column(std::string_view name) {
  const TimeseriesColumn* found = nullptr;
  for_each_column(true, [&](const TimeseriesColumn& column) {
    if (column.name == name) found = &column;
  });
  if (found == nullptr) {
    throw std::out_of_range(fmt::format("timeseries.csv has no column '{}'", name));
  }
  return *found;
}

TimeseriesWriter::TimeseriesWriter(const std::string& path, bool frictional)
    : file_(path), frictional_(frictional) {
  file_.append(timeseries_header(frictional) + "\n");
}

TimeseriesWriter::TimeseriesWriter(const std::string& path, const FileMark& mark, bool frictional)
    : file_(path, mark), frictional_(frictional) {}

std::string format_row(const protocol::OutputRow& row, bool frictional) {
  std::string text;
  for_each_column(frictional, [&](const TimeseriesColumn& column) {
    if (!text.empty()) text += ',';
    const double value = column.get(row);
    // Integer columns hold counts below 2^53, exact as doubles.
    if (column.integer) {
      fmt::format_to(std::back_inserter(text), "{}", static_cast<std::int64_t>(value));
    } else {
      fmt::format_to(std::back_inserter(text), "{:.17g}", value);
    }
  });
  return text;
}

void TimeseriesWriter::write(const protocol::OutputRow& row) {
  file_.append(format_row(row, frictional_) + "\n");
}

void TimeseriesWriter::flush() { file_.sync(); }

namespace {

// The whole field as a number of the column's kind; nullopt-like failure via the bool.
bool parse_field(std::string_view field, bool integer, double& out) {
  if (field.empty()) return false;
  const char* end = field.data() + field.size();
  if (integer) {
    std::int64_t value = 0;
    const auto [stop, error] = std::from_chars(field.data(), end, value);
    out = static_cast<double>(value);
    return error == std::errc() && stop == end;
  }
  const auto [stop, error] = std::from_chars(field.data(), end, out);
  return error == std::errc() && stop == end;
}

}  // namespace

std::vector<protocol::OutputRow> parse_rows(std::string_view text, const std::string& name) {
  // The frictional header extends the frictionless one: try the longer first.
  bool frictional = true;
  std::string header = timeseries_header(true) + "\n";
  if (text.substr(0, header.size()) != header) {
    frictional = false;
    header = timeseries_header(false) + "\n";
  }
  if (text.substr(0, header.size()) != header) {
    throw OutputError(name + ": line 1 is not the timeseries.csv header");
  }
  text.remove_prefix(header.size());
  std::vector<const TimeseriesColumn*> columns;
  for_each_column(frictional, [&](const TimeseriesColumn& column) { columns.push_back(&column); });
  std::vector<protocol::OutputRow> rows;
  std::size_t line_number = 1;
  while (!text.empty()) {
    ++line_number;
    const std::size_t newline = text.find('\n');
    if (newline == std::string_view::npos) {
      throw OutputError(fmt::format("{}: line {} has no end", name, line_number));
    }
    std::string_view rest = text.substr(0, newline);
    text.remove_prefix(newline + 1);
    protocol::OutputRow row;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const TimeseriesColumn& column = *columns[c];
      const std::size_t comma = rest.find(',');
      const std::string_view field = rest.substr(0, comma);
      const bool last = c + 1 == columns.size();
      if (last != (comma == std::string_view::npos)) {
        throw OutputError(fmt::format("{}: line {} has {} than {} fields", name, line_number,
                                      last ? "more" : "fewer", columns.size()));
      }
      double value = 0.0;
      if (!parse_field(field, column.integer, value)) {
        throw OutputError(
            fmt::format("{}: line {}: '{}' is not a number", name, line_number, field));
      }
      column.set(row, value);
      rest = last ? std::string_view{} : rest.substr(comma + 1);
    }
    rows.push_back(row);
  }
  return rows;
}

std::vector<protocol::OutputRow> mean_rows(
    const std::vector<const std::vector<protocol::OutputRow>*>& samples) {
  if (samples.empty()) return {};
  std::vector<protocol::OutputRow> mean = *samples.front();
  const double count = static_cast<double>(samples.size());
  for (std::size_t r = 0; r < mean.size(); ++r) {
    for_each_column(true, [&](const TimeseriesColumn& column) {
      if (column.mean == ColumnMean::shared) return;
      double sum = 0.0;
      for (const auto* rows : samples) sum += column.get((*rows)[r]);
      column.set(mean[r], column.mean == ColumnMean::rounded_mean
                              ? static_cast<double>(std::llround(sum / count))
                              : sum / count);
    });
    double largest = 0.0;
    for (const auto* rows : samples) {
      largest = std::max(largest, (*rows)[r].stress.max_overlap_ratio);
    }
    mean[r].stress.max_overlap_ratio = largest;
  }
  return mean;
}

}  // namespace granrheo::io
