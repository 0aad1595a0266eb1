// timeseries.csv: one row of observables every output.every steps.
//
// Columns: step,t,cycle,transient,gamma,gamma_dot,S,S_el,S_dis,S_kin,P,Z,Z_nr,rattlers,E_el,E_kin
// `transient` is 1 for rows before shear.transient_cycles periods (analysis drops them).
// Z is the mean contact number of all grains, Z_nr that of the non-rattlers. Numbers are
// written with 17 significant digits, so the file round-trips the doubles exactly.
//
// Rows go to the file whole (io::AppendOnlyFile): after any write failure the file ends in a
// complete row. A resumed run reopens the file cut back to the checkpoint's FileMark.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "io/durable_file.hpp"
#include "protocol/oscillatory_run.hpp"

namespace granrheo::io {

inline constexpr const char* kTimeseriesHeader =
    "step,t,cycle,transient,gamma,gamma_dot,S,S_el,S_dis,S_kin,P,Z,Z_nr,rattlers,E_el,E_kin";

class TimeseriesWriter {
 public:
  // A new file with its header line.
  explicit TimeseriesWriter(const std::string& path);
  // The existing file cut back to `mark` (its header and the rows before a checkpoint).
  TimeseriesWriter(const std::string& path, const FileMark& mark);

  void write(const protocol::OutputRow& row);
  // Writes out the buffered rows and fsyncs: they are on disk.
  void flush();
  const FileMark& mark() const { return file_.mark(); }

 private:
  AppendOnlyFile file_;
};

// One CSV row (without newline), as written by TimeseriesWriter.
std::string format_row(const protocol::OutputRow& row);

// The rows of a timeseries.csv text as written by TimeseriesWriter (header line first), exactly:
// every number was written with 17 significant digits. StressSample::max_overlap_ratio is not a
// column and reads as 0. Throws OutputError naming `name` and the line on anything else.
std::vector<protocol::OutputRow> parse_rows(std::string_view text, const std::string& name);

}  // namespace granrheo::io
