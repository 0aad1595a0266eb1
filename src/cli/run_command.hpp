// `granrheo run`: config -> packing -> oscillatory shear -> output directory.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace granrheo::cli {

struct RunOptions {
  std::optional<std::string> config_path;
  std::vector<std::string> overrides;  // "section.key=value"
  std::optional<std::string> output_dir;
  int threads = 0;  // 0: OpenMP's default
  bool quiet = false;
  // Continue the run in this directory from its checkpoint(s), with its config.toml (--set may
  // change the checkpoint cadence; a key that decides the physics or outputs is refused).
  std::optional<std::string> resume_dir;
  bool overwrite = false;  // replace the output of another run in output.dir
};

// Exit codes: 0 success, 1 the simulation failed (blew up, write error), 2 bad input (also a
// checkpoint that does not fit: corrupted, truncated, another version or config), 128 + signal
// when stopped by SIGINT (130) or SIGTERM (143) after writing a checkpoint.
int run_command(const RunOptions& options);

}  // namespace granrheo::cli
