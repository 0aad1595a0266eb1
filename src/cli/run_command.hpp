// `granrheo run`: config -> packing -> shear under the config's protocol -> output directory.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/time.hpp"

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
  // Stop at this step as a signal would (checkpoint, message), exit code 3; -1: never. A step
  // budget, and the tests' deterministic way of interrupting a run.
  Step stop_at_step = -1;
};

// Exit codes: 0 success, 1 the simulation failed (blew up, write error), 2 bad input (also a
// checkpoint that does not fit: corrupted, truncated, another version or config), 128 + signal
// when stopped by SIGINT (130) or SIGTERM (143) after writing a checkpoint, 3 when stopped by
// --stop-at-step after writing a checkpoint.
int run_command(const RunOptions& options);

}  // namespace granrheo::cli
