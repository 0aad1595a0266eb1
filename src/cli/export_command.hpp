// `granrheo export-lammps`: prepares the packing that `granrheo run` would shear for a config (or
// reads it from system.packing) and writes it as a LAMMPS data file (io/lammps_data.hpp), for
// running LAMMPS on the same grains.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace granrheo::cli {

struct ExportOptions {
  std::optional<std::string> config_path;
  std::vector<std::string> overrides;  // "section.key=value"
  std::string output = "packing.data";
  int sample = 0;   // ensemble sample: the packing of seed system.seed + sample
  int threads = 0;  // 0: OpenMP's default (the packing is the same for any)
  bool quiet = false;
};

// Exit codes: 0 success, 1 the preparation or the write failed, 2 bad input.
int export_lammps_command(const ExportOptions& options);

}  // namespace granrheo::cli
