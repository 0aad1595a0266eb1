// `granrheo plot`: the figure of one or more run directories that their strain protocol calls
// for, drawn by scripts/plot_runs.py (matplotlib) run with /usr/bin/python3:
//   oscillatory   the Lissajous curve S(gamma), one curve per run;
//   steady        the flow curve S against the rate, log axes, one point per run (summary.json's
//                 analysis.flow, S_stderr as error bars);
//   sweeps        G' and G'' against gamma0 (amplitude) or omega (frequency), log axes;
//   relaxation    G(t) from relaxation.csv, log time axis.
// The legend names what differs between the runs' config.toml values (dimension, phi, omega,
// the model, ...); it is also written, as drawn, to FILE.legend.txt.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace granrheo::cli {

struct PlotOptions {
  std::vector<std::string> run_dirs;
  std::optional<std::string> output;  // FILE.png, default <run_dirs[0]>/<default_figure>.png
  std::optional<std::string> title;
  bool all = false;  // keep the transient rows (oscillatory runs)
};

// The default file name, without ".png", of a protocol's figure: lissajous, flow_curve, moduli
// (sweeps) or relaxation.
std::string default_figure(const std::string& protocol);

// Writes FILE.png, FILE.pdf and FILE.legend.txt and prints the PNG path on stdout. Runs of
// different protocols in one call are bad input. The script is looked up in
// $GRANRHEO_SCRIPTS, then next to the executable's build tree (<exe_dir>/../../../scripts and
// one level further up, for build/ and build/<preset>/ trees), then in the source tree the
// executable was built from.
// Exit codes: 0 success, 1 the script or python failed, 2 bad input (runs are read and checked
// before python starts).
int plot_command(const PlotOptions& options);

}  // namespace granrheo::cli
