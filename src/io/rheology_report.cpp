#include "io/rheology_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <span>
#include <stdexcept>

#include "analysis/block_average.hpp"
#include "analysis/fit.hpp"
#include "analysis/oscillatory.hpp"
#include "io/timeseries.hpp"

namespace granrheo::io {

namespace {

// The scalar fields of an oscillation's analysis, in analysis.csv's column order.
constexpr const char* kOscillationColumns[] = {"cycles",
                                               "S0",
                                               "G_storage",
                                               "G_loss",
                                               "G_abs",
                                               "tan_delta",
                                               "I3_I1",
                                               "I5_I1",
                                               "e1",
                                               "e3",
                                               "v1",
                                               "v3",
                                               "G_M",
                                               "G_L",
                                               "energy_per_cycle",
                                               "plastic_ratio",
                                               "kv_S0",
                                               "kv_G",
                                               "kv_eta",
                                               "kv_r2"};

// The time-averaged columns of a steady run (or one at rest), each as NAME_mean, NAME_stderr.
constexpr const char* kAveragedColumns[] = {"S", "S_el", "S_dis", "S_kin", "P",
                                            "Z", "Z_nr", "E_el",  "E_kin", "D"};

constexpr const char* kRelaxationColumns[] = {"gamma0",     "ramp_time",  "S_end_ramp",
                                              "G_end_ramp", "S_residual", "S_residual_stderr",
                                              "G_residual", "t_half"};

double at(const std::vector<double>& values, std::size_t n) {
  return n < values.size() ? values[n] : std::nan("");
}

bool is_oscillation(const StrainProtocol& protocol) {
  return protocol.kind() != "steady" && protocol.kind() != "relaxation" && protocol.gamma0() > 0.0;
}
bool is_sweep(const StrainProtocol& protocol) {
  return protocol.kind() == "amplitude-sweep" || protocol.kind() == "frequency-sweep";
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (file == nullptr || std::fputs(text.c_str(), file) < 0 || std::fclose(file) != 0) {
    throw std::runtime_error(path.string() + ": write failed");
  }
}

// The mean and block-averaged standard error of one column over the measured rows.
void add_average(nlohmann::json& out, const std::string& name,
                 const std::vector<protocol::OutputRow>& rows, const StrainProtocol& protocol) {
  const TimeseriesColumn& column = timeseries_column(name);
  std::vector<double> values;
  for (const protocol::OutputRow& row : rows) {
    if (!protocol.transient(row.t)) values.push_back(column.get(row));
  }
  const bool finite =
      std::all_of(values.begin(), values.end(), [](double value) { return std::isfinite(value); });
  if (values.size() < 2 || !finite) {
    out[name + "_mean"] = std::nan("");
    out[name + "_stderr"] = std::nan("");
    return;
  }
  const analysis::BlockAverage average = analysis::block_average(values);
  out[name + "_mean"] = average.mean;
  out[name + "_stderr"] = average.standard_error;
  if (name == "S") {
    out["samples"] = average.samples;
    out["S_block_size"] = average.block_size;
    out["S_blocks"] = average.blocks;
    out["S_stderr_plateau"] = average.plateau;
  }
}

nlohmann::json analyse_averages(const StrainProtocol& protocol,
                                const std::vector<protocol::OutputRow>& rows) {
  nlohmann::json out;
  const StrainSegment& segment = protocol.segments().back();
  out["rate"] = segment.shape == StrainShape::linear ? segment.rate : 0.0;
  double t_first = std::numeric_limits<double>::infinity(), t_last = -t_first;
  for (const protocol::OutputRow& row : rows) {
    if (protocol.transient(row.t)) continue;
    t_first = std::min(t_first, row.t);
    t_last = std::max(t_last, row.t);
  }
  out["t_begin"] = std::isfinite(t_first) ? t_first : std::nan("");
  out["t_end"] = std::isfinite(t_last) ? t_last : std::nan("");
  out["strain_measured"] =
      std::isfinite(t_first) ? protocol.strain(t_last) - protocol.strain(t_first) : 0.0;
  for (const char* name : kAveragedColumns) add_average(out, name, rows, protocol);
  return out;
}

nlohmann::json analyse_relaxation(const StrainProtocol& protocol,
                                  const std::vector<protocol::OutputRow>& rows) {
  const StrainSegment& ramp = protocol.segments().front();
  const StrainSegment& hold = protocol.segments().back();
  const double gamma0 = hold.gamma_begin;
  nlohmann::json out;
  out["gamma0"] = gamma0;
  out["ramp_time"] = ramp.t_end - ramp.t_begin;
  // The first row of the hold is G(0+); the residual is the average over the last tenth.
  std::vector<const protocol::OutputRow*> held;
  for (const protocol::OutputRow& row : rows) {
    if (row.t >= hold.t_begin) held.push_back(&row);
  }
  const double nan = std::nan("");
  if (held.empty()) {
    for (const char* column : kRelaxationColumns) {
      if (!out.contains(column)) out[column] = nan;
    }
    return out;
  }
  const double s_start = held.front()->stress.shear_stress;
  out["S_end_ramp"] = s_start;
  out["G_end_ramp"] = s_start / gamma0;
  const double t_tail = hold.t_end - 0.1 * (hold.t_end - hold.t_begin);
  std::vector<double> tail;
  for (const protocol::OutputRow* row : held) {
    if (row->t >= t_tail) tail.push_back(row->stress.shear_stress);
  }
  if (tail.size() >= 2 &&
      std::all_of(tail.begin(), tail.end(), [](double value) { return std::isfinite(value); })) {
    const analysis::BlockAverage residual = analysis::block_average(tail);
    out["S_residual"] = residual.mean;
    out["S_residual_stderr"] = residual.standard_error;
    out["G_residual"] = residual.mean / gamma0;
  } else {
    out["S_residual"] = tail.empty() ? nan : tail.back();
    out["S_residual_stderr"] = nan;
    out["G_residual"] = tail.empty() ? nan : tail.back() / gamma0;
  }
  // The first time after the ramp at which S has fallen to half its value at the ramp's end.
  double t_half = nan;
  for (const protocol::OutputRow* row : held) {
    if (row->stress.shear_stress <= 0.5 * s_start) {
      t_half = row->t - hold.t_begin;
      break;
    }
  }
  out["t_half"] = t_half;
  return out;
}

std::string format_field(const nlohmann::json& record, const std::string& column) {
  const auto found = record.find(column);
  if (found == record.end() || found->is_null()) return "nan";
  if (found->is_boolean()) return found->get<bool>() ? "1" : "0";
  if (found->is_number_integer()) return fmt::format("{}", found->get<std::int64_t>());
  return fmt::format("{:.17g}", found->get<double>());
}

}  // namespace

MeasuredWindow measured_window(const StrainSegment& segment) {
  MeasuredWindow window;
  window.cycles = static_cast<int>(std::floor(segment.cycles - segment.transient_cycles + 1e-9));
  window.t_begin = segment.transient_end;
  window.t_end = window.t_begin + window.cycles * segment.period();
  return window;
}

analysis::Series to_series(const std::vector<protocol::OutputRow>& rows,
                           const StrainProtocol& protocol) {
  analysis::Series series;
  series.protocol = protocol;
  for (const protocol::OutputRow& row : rows) {
    series.t.push_back(row.t);
    series.gamma.push_back(row.gamma);
    series.gamma_dot.push_back(row.gamma_dot);
    series.S.push_back(row.stress.shear_stress);
  }
  return series;
}

std::pair<double, double> last_cycle_range(const StrainProtocol& protocol,
                                           const analysis::Series& series) {
  double low = std::numeric_limits<double>::infinity(), high = -low;
  const StrainSegment& last = protocol.segments().back();
  const bool periodic = last.shape == StrainShape::cosine;
  const double from = last.t_begin + (last.cycles - 1.0) * last.period();
  for (std::size_t i = 0; i < series.size(); ++i) {
    const bool counted = periodic ? series.t[i] >= from : !protocol.transient(series.t[i]);
    if (!counted) continue;
    low = std::min(low, series.S[i]);
    high = std::max(high, series.S[i]);
  }
  return {low, high};
}

nlohmann::json analyse_oscillation(const analysis::Series& series, const StrainSegment& segment) {
  nlohmann::json out;
  const MeasuredWindow window = measured_window(segment);
  analysis::Series measured = analysis::select_window(series, window.t_begin, window.t_end);
  if (window.cycles < 1 || measured.size() < 16) {
    out["cycles"] = 0;
    return out;
  }
  // The segment on its own clock: gamma - gamma_begin = gamma0 (1 - cos(omega t')).
  measured.protocol = StrainProtocol::oscillatory(segment.gamma0, segment.omega, segment.cycles,
                                                  segment.transient_cycles);
  for (std::size_t i = 0; i < measured.size(); ++i) {
    measured.t[i] -= segment.t_begin;
    measured.gamma[i] -= segment.gamma_begin;
  }
  const analysis::OscillatoryResult r = analysis::analyze_oscillatory(measured);
  out["cycles"] = r.cycles;
  out["S0"] = r.S0;
  out["G_storage"] = r.G_storage;
  out["G_loss"] = r.G_loss;
  out["G_abs"] = r.G_abs;
  out["tan_delta"] = r.tan_delta;
  out["I3_I1"] = r.I3_I1;
  out["I5_I1"] = r.I5_I1;
  out["e1"] = at(r.e, 1);
  out["e3"] = at(r.e, 3);
  out["v1"] = at(r.v, 1);
  out["v3"] = at(r.v, 3);
  out["G_M"] = r.G_M;
  out["G_L"] = r.G_L;
  out["energy_per_cycle"] = r.energy_per_cycle;
  out["plastic_ratio"] = r.plastic_ratio;
  const analysis::KelvinVoigtFit kv = analysis::fit_kelvin_voigt(std::span(&measured, 1));
  out["kv_S0"] = kv.S0;
  out["kv_G"] = kv.G;
  out["kv_eta"] = kv.eta;
  out["kv_r2"] = kv.lsq.r2;
  return out;
}

std::vector<nlohmann::json> analyse_rows(const StrainProtocol& protocol,
                                         const std::vector<protocol::OutputRow>& rows) {
  if (protocol.kind() == "relaxation") return {analyse_relaxation(protocol, rows)};
  if (!is_oscillation(protocol)) return {analyse_averages(protocol, rows)};
  const analysis::Series series = to_series(rows, protocol);
  std::vector<nlohmann::json> records;
  const auto& segments = protocol.segments();
  for (std::size_t p = 0; p < segments.size(); ++p) {
    nlohmann::json record = analyse_oscillation(series, segments[p]);
    if (is_sweep(protocol)) {
      nlohmann::json point = {
          {"point", p}, {"gamma0", segments[p].gamma0}, {"omega", segments[p].omega}};
      const MeasuredWindow window = measured_window(segments[p]);
      double low = std::numeric_limits<double>::infinity(), high = -low;
      for (std::size_t i = 0; i < series.size(); ++i) {
        if (series.t[i] < window.t_begin || series.t[i] >= window.t_end) continue;
        low = std::min(low, series.S[i]);
        high = std::max(high, series.S[i]);
      }
      point["S_max"] = std::isfinite(high) ? high : std::nan("");
      point["S_min"] = std::isfinite(low) ? low : std::nan("");
      point.update(record);
      record = point;
    }
    records.push_back(record);
  }
  return records;
}

std::vector<std::string> analysis_columns(const StrainProtocol& protocol) {
  std::vector<std::string> columns;
  if (protocol.kind() == "relaxation") {
    columns.assign(std::begin(kRelaxationColumns), std::end(kRelaxationColumns));
  } else if (!is_oscillation(protocol)) {
    columns = {"rate", "strain_measured"};
    for (const char* name : kAveragedColumns) {
      columns.push_back(std::string(name) + "_mean");
      columns.push_back(std::string(name) + "_stderr");
    }
    columns.push_back("S_blocks");
    columns.push_back("S_stderr_plateau");
  } else {
    if (is_sweep(protocol)) columns = {"point", "gamma0", "omega", "S_max", "S_min"};
    columns.insert(columns.end(), std::begin(kOscillationColumns), std::end(kOscillationColumns));
  }
  return columns;
}

nlohmann::json write_rheology(const std::filesystem::path& dir, const StrainProtocol& protocol,
                              int phase_bins, const std::vector<LabelledRows>& runs,
                              const std::vector<const std::vector<protocol::OutputRow>*>& samples) {
  const std::vector<std::string> columns = analysis_columns(protocol);
  std::string text = "label";
  for (const std::string& column : columns) {
    text += ',';
    text += column;
  }
  text += '\n';
  std::vector<std::vector<nlohmann::json>> records;
  for (const LabelledRows& run : runs) {
    records.push_back(analyse_rows(protocol, *run.rows));
    for (const nlohmann::json& record : records.back()) {
      text += run.label;
      for (const std::string& column : columns) {
        text += ',';
        text += format_field(record, column);
      }
      text += '\n';
    }
  }
  write_text(dir / "analysis.csv", text);

  nlohmann::json analysis;
  analysis["protocol"] = protocol.kind();
  const std::vector<nlohmann::json>& own = records.back();
  if (protocol.kind() == "relaxation") {
    analysis["relaxation"] = own.front();
    // G(t) after the ramp, of the run's own (ensemble) rows.
    std::string curve = "t_since_ramp,gamma,S,G\n";
    const StrainSegment& hold = protocol.segments().back();
    for (const protocol::OutputRow& row : *runs.back().rows) {
      if (row.t < hold.t_begin) continue;
      curve += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g}\n", row.t - hold.t_begin, row.gamma,
                           row.stress.shear_stress, row.stress.shear_stress / hold.gamma_begin);
    }
    write_text(dir / "relaxation.csv", curve);
  } else if (!is_oscillation(protocol)) {
    analysis[protocol.kind() == "steady" ? "flow" : "rest"] = own.front();
  } else if (is_sweep(protocol)) {
    analysis["points"] = own;
  } else {
    const MeasuredWindow window = measured_window(protocol.segments().front());
    analysis["measured_cycles"] = window.cycles;
    analysis["t_begin"] = window.t_begin;
    analysis["t_end"] = window.t_end;
    analysis["ensemble"] = own.front();
    if (window.cycles >= 1 && !samples.empty()) {
      std::vector<analysis::Series> series;
      for (const auto* rows : samples) series.push_back(to_series(*rows, protocol));
      const std::vector<analysis::PhaseBin> bins =
          analysis::phase_bins(series, window.t_begin, window.t_end, phase_bins);
      std::string lissajous = "theta_begin,theta_end,count,gamma,S,S_stderr\n";
      for (const analysis::PhaseBin& bin : bins) {
        lissajous +=
            fmt::format("{:.17g},{:.17g},{},{:.17g},{:.17g},{:.17g}\n", bin.theta_begin,
                        bin.theta_end, bin.count, bin.gamma_mean, bin.S_mean, bin.S_stderr);
      }
      write_text(dir / "lissajous.csv", lissajous);
    }
  }
  if (records.size() > 1) {
    // Labelled: a failed sample has no record, so the index alone would not name the sample.
    std::vector<nlohmann::json> samples_out;
    for (std::size_t k = 0; k + 1 < records.size(); ++k) {
      nlohmann::json record =
          records[k].size() == 1 ? records[k].front() : nlohmann::json{{"points", records[k]}};
      record["label"] = runs[k].label;
      samples_out.push_back(record);
    }
    analysis["samples"] = samples_out;
  }
  return analysis;
}

}  // namespace granrheo::io
