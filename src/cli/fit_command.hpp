// `granrheo fit`: fits a constitutive model jointly to one or more run directories (DEM runs or
// model runs), leaving out their transient rows; prints a table and writes the fit as JSON.
//
// `--model herschel-bulkley` fits the flow curve of steady runs instead,
//   S = S_c + A gamma_dot^n   (analysis/flow_curve.hpp),
// one point per run: (rate, S_mean, S_stderr) of summary.json's analysis.flow, weighted by
// 1 / S_stderr^2 (unit weights when every S_stderr is 0, as in a model run). n is free unless
// --exponent fixes it (the paper's eq. (14): n = 2/5).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace granrheo::cli {

struct FitOptions {
  std::vector<std::string> run_dirs;
  std::string model;
  std::optional<std::string> output;  // default <run_dirs[0]>/fit-<model>.json
  bool offset = false;                // also fit a constant stress S0 (residual stress)
  // The rate exponent held fixed: otsuki-hayakawa's p (unset: the paper's 2/5), or
  // herschel-bulkley's n (unset: n is fitted).
  std::optional<double> exponent;
  bool quiet = false;  // no table on stdout, no messages on stderr
};

inline constexpr double kOtsukiHayakawaExponent = 0.4;
inline constexpr const char* kHerschelBulkley = "herschel-bulkley";

// Exit codes: 0 success, 1 the JSON could not be written, 2 bad input. A Herschel-Bulkley fit
// that the points cannot determine (too few distinct rates, the exponent at an end of its range,
// ...) is a result, not a failure: it is printed and written with "determined": false and the
// reason, and the exit code is 0.
int fit_command(const FitOptions& options);

}  // namespace granrheo::cli
