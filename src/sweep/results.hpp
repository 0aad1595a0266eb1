// A sweep's state and tables, read off its directory (docs/sweeps.md):
//
//   DIR/sweep.json          the sweep (sweep_file.hpp's describe)
//   DIR/points.csv          index -> parameters -> directory
//   DIR/points/NAME/        each point's ordinary run directory
//   DIR/packings/           the prepared packings the points share
//   DIR/logs/NAME.log       what the point's process wrote (local and MPI runs)
//   DIR/logs/NAME.failed    JSON: why the point's last attempt failed (exit code, reason)
//   DIR/sweep.csv           one row per point: parameters, status, results
//   DIR/summary.csv         one row per combination: mean and standard error over the samples
//
// Whatever ran the points (the local pool, MPI ranks, a Slurm array, Snakemake), the state is
// in these files, so `granrheo collect DIR` gives the same tables.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace granrheo::sweep {

enum class Status { pending, interrupted, failed, done };
const char* status_name(Status status);

struct Outcome {
  Status status = Status::pending;
  int exit_code = 0;   // of the failed attempt; 0 otherwise
  std::string reason;  // one line: why it failed
};

// The files of point NAME.
std::filesystem::path point_path(const std::filesystem::path& dir, const std::string& name);
std::filesystem::path log_path(const std::filesystem::path& dir, const std::string& name);
std::filesystem::path failure_path(const std::filesystem::path& dir, const std::string& name);

// done: its summary.json says completed. failed: its last attempt left DIR/logs/NAME.failed, or
// its summary.json says failed. interrupted: started (config.toml written), not finished.
// pending: not started.
Outcome point_outcome(const std::filesystem::path& dir, const std::string& name);

// Records (atomically) why point NAME failed, or removes the record.
void record_failure(const std::filesystem::path& dir, const std::string& name, int exit_code,
                    const std::string& reason);
void clear_failure(const std::filesystem::path& dir, const std::string& name);

// The line that starts each attempt's messages in a point's log.
inline constexpr const char* kAttemptMarker = "==== granrheo sweep: attempt of";

// The last line of a log's last attempt that reports an error ("granrheo: error: ..."), else
// that attempt's last line; without the program's prefix.
std::string last_error_line(const std::filesystem::path& log);

struct Collected {
  int points = 0;
  int done = 0;
  int failed = 0;
  int unfinished = 0;  // pending or interrupted
  std::vector<std::string> failed_names;
};

// Reads DIR/sweep.json and every point's files, writes DIR/sweep.csv and DIR/summary.csv
// (atomically). Throws std::runtime_error when DIR holds no sweep.
Collected collect(const std::filesystem::path& dir);

// DIR/sweep.json, parsed; throws std::runtime_error naming the file.
nlohmann::json read_description(const std::filesystem::path& dir);

}  // namespace granrheo::sweep
