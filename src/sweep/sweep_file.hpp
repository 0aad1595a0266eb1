// A sweep: many ordinary runs over the values of config keys (docs/sweeps.md).
//
// The sweep file names a base config (a file, or the built-in default), fixed overrides and the
// axes:
//
//   base = "examples/paper-fig2-omega1e-2.toml"   # optional; relative to the current directory
//   [set]                                         # fixed overrides, as --set
//   "system.n" = 1000
//   [sweep]                                       # the axes
//   "shear.gamma0" = { log = [1e-4, 1.0, 9] }     # or { lin = [a, b, n] }, or a list
//   "system.phi" = [0.66, 0.67, 0.68]
//   samples = 4                                   # seeds seed ... seed + 3 for every point
//   combine = "product"                           # or "zip"
//
// Expanding it gives the points: one run each, with its own directory DIR/points/NAME whose
// name is read off its parameters. The axes are taken in the order of their keys (TOML tables
// are unordered), the last varying fastest, and the samples fastest of all. The same file always
// gives the same points, names and order; nothing here depends on the directory's state.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/config.hpp"

namespace granrheo::sweep {

// How an axis's values were given: plots draw log-spaced axes on log scales.
enum class Spacing { list, lin, log };
const char* spacing_name(Spacing spacing);

struct Axis {
  std::string key;   // the config key, "shear.gamma0"
  std::string name;  // its short name in directory names: the leaf, or the key if not unique
  Spacing spacing = Spacing::list;
  std::vector<std::string> values;             // TOML literals, as `--set key=value` takes them
  std::vector<std::string> labels;             // distinct, file-name-safe text of each value
  std::vector<std::optional<double>> numbers;  // the numeric values; nullopt for others
  std::vector<std::string> texts;              // the values as tables show them (strings unquoted)
};

struct Point {
  int index = 0;        // the row of points.csv, and `--point I`
  int combination = 0;  // which combination of axis values (the samples share it)
  int sample = 0;       // 0 ... samples - 1
  std::uint64_t seed = 0;
  std::vector<int> value_of_axis;  // per axis, the index of its value
  std::string name;                // the directory DIR/points/NAME
  io::Config config;               // base, [set], the axis values, the seed and output.dir
  std::string invalid;             // the config's validation error; empty when it is valid
};

struct Sweep {
  std::string source;              // the sweep file, for messages
  std::string base;                // the base config file; empty: the built-in default
  std::vector<std::string> fixed;  // [set] as "key=literal"
  std::vector<Axis> axes;
  int samples = 1;
  bool zip = false;
  io::Config base_config;  // the base with [set] applied
  std::vector<Point> points;
};

// Reads and expands a sweep file whose points write under `out_dir`. A bad file (unknown key,
// empty axis, a key that is not a config key, a value of the wrong type) throws io::ConfigError
// with one line naming the file and the key. A value of the right type that the config's
// validation refuses (phi = 1.5) is not an error here: that point carries `invalid` and fails
// when run, while the other points run.
Sweep load_sweep(const std::string& path, const std::string& out_dir);
Sweep parse_sweep(const std::string& text, const std::string& source, const std::string& out_dir);

// DIR/points/NAME, the point's run directory.
std::string point_dir(const std::string& out_dir, const Point& point);

// The text of DIR/points.csv: index, name, sample, seed, one column per axis key, dir (relative
// to DIR).
std::string points_table(const Sweep& sweep);

// DIR/sweep.json: the axes, the points and the resolved base config. Whether a directory holds
// this sweep is decided by comparing it; `granrheo collect` reads it back.
nlohmann::json describe(const Sweep& sweep);

// One CSV field: quoted (with quotes doubled) when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& text);

}  // namespace granrheo::sweep
