#include "io/timeseries.hpp"

#include <fmt/format.h>

#include <charconv>
#include <system_error>

namespace granrheo::io {

TimeseriesWriter::TimeseriesWriter(const std::string& path) : file_(path) {
  file_.append(std::string(kTimeseriesHeader) + "\n");
}

TimeseriesWriter::TimeseriesWriter(const std::string& path, const FileMark& mark)
    : file_(path, mark) {}

std::string format_row(const protocol::OutputRow& row) {
  const auto& s = row.stress;
  return fmt::format(
      "{},{:.17g},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},"
      "{:.17g},{:.17g},{},{:.17g},{:.17g}",
      row.step, row.t, row.cycle, row.transient ? 1 : 0, row.gamma, row.gamma_dot, s.shear_stress,
      s.shear_stress_elastic, s.shear_stress_dissipative, s.shear_stress_kinetic, s.pressure,
      s.contact_number, row.network.contact_number_non_rattlers, row.network.rattlers,
      s.elastic_energy, s.kinetic_energy);
}

void TimeseriesWriter::write(const protocol::OutputRow& row) {
  file_.append(format_row(row) + "\n");
}

void TimeseriesWriter::flush() { file_.sync(); }

namespace {

// Reads the comma-separated fields of one line in column order.
class FieldCursor {
 public:
  FieldCursor(std::string_view line, const std::string& name, std::size_t line_number)
      : rest_(line), name_(name), line_number_(line_number) {}

  template <class T>
  T next() {
    const std::size_t comma = rest_.find(',');
    const std::string_view field = rest_.substr(0, comma);
    rest_ = comma == std::string_view::npos ? std::string_view{} : rest_.substr(comma + 1);
    done_ = comma == std::string_view::npos;
    T value{};
    const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (error != std::errc() || end != field.data() + field.size() || field.empty()) {
      throw OutputError(
          fmt::format("{}: line {}: '{}' is not a number", name_, line_number_, field));
    }
    return value;
  }

  bool done() const { return done_; }

 private:
  std::string_view rest_;
  const std::string& name_;
  std::size_t line_number_;
  bool done_ = false;
};

}  // namespace

std::vector<protocol::OutputRow> parse_rows(std::string_view text, const std::string& name) {
  const std::string header = std::string(kTimeseriesHeader) + "\n";
  if (text.substr(0, header.size()) != header) {
    throw OutputError(name + ": line 1 is not the timeseries.csv header");
  }
  text.remove_prefix(header.size());
  std::vector<protocol::OutputRow> rows;
  std::size_t line_number = 1;
  while (!text.empty()) {
    ++line_number;
    const std::size_t newline = text.find('\n');
    if (newline == std::string_view::npos) {
      throw OutputError(fmt::format("{}: line {} has no end", name, line_number));
    }
    FieldCursor fields(text.substr(0, newline), name, line_number);
    text.remove_prefix(newline + 1);
    protocol::OutputRow row;
    auto& s = row.stress;
    row.step = fields.next<Step>();
    row.t = fields.next<double>();
    row.cycle = fields.next<std::int64_t>();
    row.transient = fields.next<int>() != 0;
    row.gamma = fields.next<double>();
    row.gamma_dot = fields.next<double>();
    s.shear_stress = fields.next<double>();
    s.shear_stress_elastic = fields.next<double>();
    s.shear_stress_dissipative = fields.next<double>();
    s.shear_stress_kinetic = fields.next<double>();
    s.pressure = fields.next<double>();
    s.contact_number = fields.next<double>();
    row.network.contact_number_non_rattlers = fields.next<double>();
    row.network.rattlers = fields.next<std::size_t>();
    s.elastic_energy = fields.next<double>();
    s.kinetic_energy = fields.next<double>();
    if (!fields.done()) {
      throw OutputError(fmt::format("{}: line {} has more than 16 fields", name, line_number));
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace granrheo::io
