// Reading a run directory back (timeseries.csv + config.toml) for the analysis library, and
// writing a constitutive model's series in the same timeseries.csv format.
//
// A run directory is whatever `granrheo run` or `granrheo model` wrote. Its config.toml is the
// resolved io::Config, plus (from `granrheo model` only) a [model] table with the model's name
// and parameters, which io::Config does not know and would reject as an unknown section; so
// `load_run_config` takes that table off before handing the rest to io::parse_config.
//
// Every error is an io::ConfigError (bad input) whose one-line message names the file, and for
// timeseries.csv the line.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analysis/series.hpp"
#include "core/time.hpp"
#include "io/config.hpp"

namespace granrheo::io {

// The [model] table of a model run's config.toml. Parameters in file order; the reader only
// checks that they are numbers, the model command checks the names against the model.
struct ModelTable {
  std::string name;
  std::vector<std::pair<std::string, double>> parameters;
};

struct RunConfig {
  Config config;
  std::optional<ModelTable> model;  // absent for a DEM run
};

// Like load_config_file, and additionally accepts and returns a [model] table.
RunConfig load_run_config(const std::string& path);

// The [model] table as TOML text (starting with the "[model]" header, ending in a newline);
// numbers are written so that they read back as the same doubles.
std::string model_table_toml(const ModelTable& model);

// One run's rows: the columns the analysis needs plus the bookkeeping columns that identify rows.
struct RunSeries {
  analysis::Series series;      // t, gamma, gamma_dot, S; protocol gamma0/omega of the run
  std::vector<Step> step;       // "step" column
  std::vector<bool> transient;  // "transient" column
  std::size_t size() const { return series.size(); }
};

// Reads timeseries.csv. Columns are found by name in the header, so extra or reordered columns
// are fine; step, t, transient, gamma, gamma_dot and S are required. t, gamma, gamma_dot and S
// must be finite, t must increase, and gamma must match `protocol` (a config.toml that belongs to
// another run would otherwise go unnoticed, and the model fits take the strain turning points
// from the protocol).
RunSeries read_timeseries(const std::string& path, const analysis::Protocol& protocol);

struct RunData {
  std::string dir;
  RunConfig config;
  RunSeries data;
};

// Reads DIR/config.toml (for gamma0, omega) and DIR/timeseries.csv.
RunData read_run(const std::string& dir);

// The rows whose transient flag is 0. The fits may drop the transient rows outright: the models'
// elastic strain is rebuilt exactly from the protocol's turning points (analysis/models.hpp),
// whichever samples are present.
analysis::Series steady_rows(const RunSeries& run);

// Writes `run` as timeseries.csv (the columns of io/timeseries.hpp, through io::format_row). A
// model only has S: the columns it does not define (S_el, S_dis, S_kin, P, Z, Z_nr, E_el, E_kin, D)
// are written as "nan", so that they cannot be mistaken for data, and the integer column rattlers
// as 0; cycle is the protocol's, as in a DEM run.
void write_timeseries(const std::string& path, const RunSeries& run);

}  // namespace granrheo::io
