// The rheology of a run, as written to analysis.csv, lissajous.csv, relaxation.csv and
// summary.json's "analysis": the bridge from the engine's rows to the pure math of
// src/analysis, one analysis per protocol (docs/protocols.md):
//   oscillatory (gamma0 > 0)   first-harmonic moduli, FT-rheology, Chebyshev coefficients,
//                              dissipated energy and the Kelvin-Voigt fit over the whole cycles
//                              after the transient; the phase-averaged Lissajous curve
//   amplitude-/frequency-sweep the same for every point of the sweep, one analysis.csv row each
//   steady, and oscillatory    the time averages of the stresses, pressure, contact numbers and
//   at gamma0 = 0 (rest)       energies after the transient, with block-averaged standard errors
//   relaxation                 G(t) = S(t) / gamma0 after the ramp (relaxation.csv), its value at
//                              the end of the ramp and the residual stress at the end
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "analysis/lissajous.hpp"
#include "analysis/series.hpp"
#include "protocol/shear_run.hpp"

namespace granrheo::io {

// The measured window of a cosine segment: its whole cycles after its transient cycles, in
// absolute time.
struct MeasuredWindow {
  double t_begin = 0.0;
  double t_end = 0.0;
  int cycles = 0;
};

MeasuredWindow measured_window(const StrainSegment& segment);

// The rows' t, gamma, gamma_dot and S under `protocol`.
analysis::Series to_series(const std::vector<protocol::OutputRow>& rows,
                           const StrainProtocol& protocol);

// The range of S over the last period of a periodic protocol's last segment (from
// t_begin + (cycles - 1) period on), or over the measured rows of any other; +-inf for no rows.
std::pair<double, double> last_cycle_range(const StrainProtocol& protocol,
                                           const analysis::Series& series);

// First-harmonic moduli, FT-rheology intensities, Chebyshev coefficients, dissipated energy and
// the Kelvin-Voigt fit over the window of one cosine segment (the series' times are taken
// relative to the segment's start); `{"cycles": 0}` when the window holds no whole cycle.
nlohmann::json analyse_oscillation(const analysis::Series& series, const StrainSegment& segment);

// One analysis record per measured point of the protocol (one for all but the sweeps).
std::vector<nlohmann::json> analyse_rows(const StrainProtocol& protocol,
                                         const std::vector<protocol::OutputRow>& rows);

// The columns of analysis.csv after "label" for this protocol, in order.
std::vector<std::string> analysis_columns(const StrainProtocol& protocol);

// A run's rows under one label ("sample-0", ..., "ensemble"; the last one is the run's own).
struct LabelledRows {
  std::string label;
  const std::vector<protocol::OutputRow>* rows;
};

// Writes analysis.csv (one row per label and point), and lissajous.csv (oscillatory, over all
// samples) or relaxation.csv (relaxation, of the last label), into `dir`; returns summary.json's
// "analysis" object. `samples` are the rows lissajous.csv bins together (the completed samples).
nlohmann::json write_rheology(const std::filesystem::path& dir, const StrainProtocol& protocol,
                              int phase_bins, const std::vector<LabelledRows>& runs,
                              const std::vector<const std::vector<protocol::OutputRow>*>& samples);

}  // namespace granrheo::io
