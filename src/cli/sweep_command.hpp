// `granrheo sweep` and `granrheo collect`: many ordinary runs over the values of config keys,
// on a pool of local processes, on MPI ranks, or one point at a time for a scheduler or a
// workflow engine (docs/sweeps.md).
#pragma once

#include <optional>
#include <string>

namespace granrheo::cli {

struct SweepOptions {
  std::string sweep_path;
  std::optional<std::string> output_dir;    // default runs/<the sweep file's stem>
  std::optional<std::string> packings_dir;  // prepared packings; default DIR/packings
  int jobs = 0;                             // points at once; 0: the cores / threads
  int threads = 1;                          // OpenMP threads of each point
  bool list = false;                        // print the points, run nothing
  std::optional<int> point;                 // run this point alone, in this process
  bool dry_run = false;                     // say what would run, write nothing
  bool quiet = false;
};

// Exit codes: 0 every point done; 1 some point failed (they are named); 2 bad input (the sweep
// file, or a directory holding another sweep); 128 + signal when stopped by SIGINT or SIGTERM
// (the points that ran have their checkpoints: the same command continues them).
int sweep_command(const SweepOptions& options);

struct CollectOptions {
  std::string dir;
  bool quiet = false;
};

// Writes DIR/sweep.csv and DIR/summary.csv. Exit codes: 0 every point done, 1 some not done (or
// failed), 2 no sweep in DIR.
int collect_command(const CollectOptions& options);

}  // namespace granrheo::cli
