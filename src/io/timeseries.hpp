// timeseries.csv: one row of observables every output.every steps.
//
// The columns are the table kTimeseriesColumns below: it drives the header, the writer, the
// readers (parse_rows, io/timeseries_reader.hpp) and the ensemble mean, so a column cannot be
// written under one name and read under another. Today's columns:
//   step,t,cycle,transient,gamma,gamma_dot,S,S_el,S_dis,S_kin,P,Z,Z_nr,rattlers,E_el,E_kin,D
// and, for a frictional contact law, sliding (kFrictionColumns).
// `transient` is 1 for rows the protocol marks transient (analysis drops them). Z is the mean
// contact number of all grains, Z_nr that of the non-rattlers. E_el, E_kin (energies) and
// D (the dashpots' dissipation rate) are sums over the box, not per grain. Numbers are written with
// 17 significant digits, so the file round-trips the doubles exactly.
//
// Rows go to the file whole (io::AppendOnlyFile): after any write failure the file ends in a
// complete row. A resumed run reopens the file cut back to the checkpoint's FileMark.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "io/durable_file.hpp"
#include "protocol/shear_run.hpp"

namespace granrheo::io {

// How the ensemble mean combines a column over the samples (paper eq. (7)'s average <.>).
enum class ColumnMean {
  shared,        // the protocol's columns, the same in every sample: taken from the first
  mean,          // the arithmetic mean, summed in sample order
  rounded_mean,  // an integer count: the mean rounded to the nearest integer
};

struct TimeseriesColumn {
  std::string_view name;
  bool integer;  // written as an integer, else with 17 significant digits
  ColumnMean mean;
  double (*get)(const protocol::OutputRow&);
  void (*set)(protocol::OutputRow&, double);
};

#define GRANRHEO_COLUMN(NAME, INTEGER, MEAN, FIELD, TYPE)                                    \
  TimeseriesColumn {                                                                         \
    NAME, INTEGER, ColumnMean::MEAN,                                                         \
        [](const protocol::OutputRow& row) { return static_cast<double>(row.FIELD); },       \
        [](protocol::OutputRow& row, double value) { row.FIELD = static_cast<TYPE>(value); } \
  }

inline constexpr std::array kTimeseriesColumns{
    GRANRHEO_COLUMN("step", true, shared, step, Step),
    GRANRHEO_COLUMN("t", false, shared, t, double),
    GRANRHEO_COLUMN("cycle", true, shared, cycle, std::int64_t),
    GRANRHEO_COLUMN("transient", true, shared, transient, bool),
    GRANRHEO_COLUMN("gamma", false, shared, gamma, double),
    GRANRHEO_COLUMN("gamma_dot", false, shared, gamma_dot, double),
    GRANRHEO_COLUMN("S", false, mean, stress.shear_stress, double),
    GRANRHEO_COLUMN("S_el", false, mean, stress.shear_stress_elastic, double),
    GRANRHEO_COLUMN("S_dis", false, mean, stress.shear_stress_dissipative, double),
    GRANRHEO_COLUMN("S_kin", false, mean, stress.shear_stress_kinetic, double),
    GRANRHEO_COLUMN("P", false, mean, stress.pressure, double),
    GRANRHEO_COLUMN("Z", false, mean, stress.contact_number, double),
    GRANRHEO_COLUMN("Z_nr", false, mean, network.contact_number_non_rattlers, double),
    GRANRHEO_COLUMN("rattlers", true, rounded_mean, network.rattlers, std::size_t),
    GRANRHEO_COLUMN("E_el", false, mean, stress.elastic_energy, double),
    GRANRHEO_COLUMN("E_kin", false, mean, stress.kinetic_energy, double),
    GRANRHEO_COLUMN("D", false, mean, stress.dissipation_rate, double),
};

// A frictional law's run writes these after the columns above (a frictionless run's file keeps
// the columns it always had): `sliding`, the fraction of the contacts at the Coulomb limit.
inline constexpr std::array kFrictionColumns{
    GRANRHEO_COLUMN("sliding", false, mean, stress.sliding_fraction, double),
};

#undef GRANRHEO_COLUMN

// Every column of a run's file in order: kTimeseriesColumns, then kFrictionColumns if
// `frictional`.
template <class Visit>
void for_each_column(bool frictional, Visit&& visit) {
  for (const TimeseriesColumn& column : kTimeseriesColumns) visit(column);
  if (frictional) {
    for (const TimeseriesColumn& column : kFrictionColumns) visit(column);
  }
}

// The header line (without newline): the column names joined by commas.
std::string timeseries_header(bool frictional = false);

// The column of that name; throws std::out_of_range for a name not in the table.
const TimeseriesColumn& timeseries_column(std::string_view name);

class TimeseriesWriter {
 public:
  // A new file with its header line; `frictional`: with kFrictionColumns.
  explicit TimeseriesWriter(const std::string& path, bool frictional = false);
  // The existing file cut back to `mark` (its header and the rows before a checkpoint).
  TimeseriesWriter(const std::string& path, const FileMark& mark, bool frictional = false);

  void write(const protocol::OutputRow& row);
  // Writes out the buffered rows and fsyncs: they are on disk.
  void flush();
  const FileMark& mark() const { return file_.mark(); }

 private:
  AppendOnlyFile file_;
  bool frictional_;
};

// One CSV row (without newline), as written by TimeseriesWriter.
std::string format_row(const protocol::OutputRow& row, bool frictional = false);

// The rows of a timeseries.csv text as written by TimeseriesWriter (header line first, with or
// without kFrictionColumns), exactly: every number was written with 17 significant digits.
// StressSample::max_overlap_ratio is not a column and reads as 0, and so do the friction
// columns of a file without them. Throws OutputError naming `name` and the line on anything
// else.
std::vector<protocol::OutputRow> parse_rows(std::string_view text, const std::string& name);

// The ensemble mean of samples that share their row times, row by row, column by column as
// kTimeseriesColumns says; max_overlap_ratio is the maximum over the samples. Empty for no
// samples.
std::vector<protocol::OutputRow> mean_rows(
    const std::vector<const std::vector<protocol::OutputRow>*>& samples);

}  // namespace granrheo::io
