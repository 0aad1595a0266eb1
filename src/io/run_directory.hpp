// A run directory and everything in it: the lock, config.toml, every sample's timeseries.csv
// and trajectory.xyz (the top level for a single sample, sample-K/ for an ensemble, whose top
// level then holds the ensemble mean), the checkpoints and their validation on a resume.
//
// The directory is locked (flock on DIR/run.lock, which records the holder's pid and host) for
// the object's whole life, so that two runs, or a run and a resume, cannot write into one
// directory at once: the second is refused with one line naming the holder. The lock goes with
// the process, whatever way it ends.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/checkpoint.hpp"
#include "io/config.hpp"
#include "io/durable_file.hpp"
#include "io/timeseries.hpp"
#include "protocol/ensemble.hpp"

namespace granrheo::io {

// Files `granrheo run` writes into a run directory (and into each sample-K/ of an ensemble).
// The .tmp files are what a run killed inside write_file_atomically leaves behind.
inline constexpr const char* kRunFiles[] = {
    "config.toml",        "summary.json",    "timeseries.csv",  "analysis.csv",
    "lissajous.csv",      "relaxation.csv",  "trajectory.xyz",  "checkpoint.bin",
    "checkpoint.bin.tmp", "config.toml.tmp", "summary.json.tmp"};

// An exclusive flock on DIR/run.lock, held until destroyed; throws ConfigError naming
// output.dir and the holder when another process holds it.
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::filesystem::path& dir);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

class RunDirectory {
 public:
  // Creates and locks config.output.dir.
  explicit RunDirectory(const Config& config);

  // A new run claims the directory: one holding another run's files is refused (ConfigError),
  // unless `overwrite`, which removes them.
  void claim(bool overwrite) const;

  const std::filesystem::path& dir() const { return dir_; }
  int samples() const { return static_cast<int>(files_.size()); }
  const std::filesystem::path& sample_dir(int k) const { return file(k).dir; }
  std::string checkpoint_path(int k) const { return (file(k).dir / "checkpoint.bin").string(); }
  // The step of sample k's last valid checkpoint on disk, -1: none.
  Step checkpoint_step(int k) const { return file(k).checkpoint_step; }
  bool any_resumed() const;

  // A new run's config.toml (written atomically).
  void write_config() const;

  // A resume: loads and checks every sample's checkpoint against the config and the files it
  // records, before any file is touched; throws CheckpointError or OutputError naming the
  // problem. A sample without a checkpoint starts afresh.
  template <int D>
  void load_resume_points(const protocol::ShearRun& run);

  // Opens every sample's outputs: new files, or a resumed sample's cut back to its checkpoint.
  void open_outputs(const protocol::ShearRun& run);

  // Sample k's resume point (once), with the restore of its checkpoint; nullopt: start afresh.
  template <int D>
  std::optional<protocol::ResumedSample<D>> take_resume_point(int k);

  void write_row(int k, const protocol::OutputRow& row);
  void write_frame(int k, const protocol::Frame& frame);
  void record_preparation(int k, const protocol::SampleResult& prepared);
  // Sample k's checkpoint: its outputs are synced first, so that the lengths it records are on
  // disk; the file replaces the previous checkpoint atomically.
  template <int D>
  void save_checkpoint(int k, protocol::Simulation<D>& simulation, const protocol::RunState& state);
  // Every output on disk.
  void sync();

  // The ensemble's mean rows as the top level's timeseries.csv (an ensemble only).
  void write_mean_timeseries(const std::vector<protocol::OutputRow>& rows) const;

 private:
  struct SampleFiles {
    std::filesystem::path dir;
    std::uint64_t seed = 0;
    std::optional<CheckpointImage> image;  // a resumed sample's checkpoint, until restored
    std::optional<std::vector<protocol::OutputRow>> resumed_rows;
    SampleCheckpoint checkpoint;  // resumed: the loaded one; then the last one written
    Step checkpoint_step = -1;
    std::int64_t rows = 0;
    std::unique_ptr<TimeseriesWriter> timeseries;
    std::unique_ptr<AppendOnlyFile> trajectory;
  };
  const SampleFiles& file(int k) const { return files_[static_cast<std::size_t>(k)]; }
  SampleFiles& file(int k) { return files_[static_cast<std::size_t>(k)]; }

  Config config_;
  std::filesystem::path dir_;
  std::uint64_t hash_ = 0;
  std::unique_ptr<DirectoryLock> lock_;
  std::vector<SampleFiles> files_;
};

}  // namespace granrheo::io
