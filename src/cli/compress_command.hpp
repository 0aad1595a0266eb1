// `granrheo compress`: jams a packing by compression with the config's contact law, friction
// included (protocol/compression.hpp), from grains at rest at a dilute packing fraction up to a
// small target pressure. The run directory gets config.toml (the config of the starting
// packing: system.phi is the start), compression.csv (one row per observation: phi, pressure,
// energies, contact numbers) and summary.json (the options and the jammed state: phi, P, Z).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "protocol/compression.hpp"

namespace granrheo::cli {

struct CompressOptions {
  std::optional<std::string> config_path;
  std::vector<std::string> overrides;  // "section.key=value"
  std::string output;                  // run directory (required)
  double start_phi = 0.5;              // FIRE prepares the grains here, then the compression
  protocol::CompressionOptions compression;
  int threads = 0;
  bool overwrite = false;
  bool quiet = false;
};

// Exit codes: 0 jammed, 1 failed (a limit reached, a blow-up, an unwritable directory), 2 bad
// input, 128 + signal when stopped.
int compress_command(const CompressOptions& options);

}  // namespace granrheo::cli
