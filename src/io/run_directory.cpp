#include "io/run_directory.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "contact/laws.hpp"
#include "io/trajectory.hpp"

namespace granrheo::io {

namespace fs = std::filesystem;

DirectoryLock::DirectoryLock(const fs::path& dir) {
  const std::string path = (dir / "run.lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw ConfigError(fmt::format("output.dir: cannot open '{}': {}", path, std::strerror(errno)));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    std::string holder(256, '\0');
    const ssize_t got = ::pread(fd_, holder.data(), holder.size() - 1, 0);
    holder.resize(got > 0 ? static_cast<std::size_t>(got) : 0);
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == '\0')) holder.pop_back();
    ::close(fd_);
    fd_ = -1;
    if (error != EWOULDBLOCK) {
      throw ConfigError(
          fmt::format("output.dir: cannot lock '{}': {}", path, std::strerror(error)));
    }
    throw ConfigError(fmt::format(
        "output.dir: '{}' is in use by another granrheo run ({}); wait for it to end or choose "
        "another --out",
        dir.string(), holder.empty() ? "holder unknown" : holder));
  }
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  const std::string holder = fmt::format("pid {} on {}\n", ::getpid(), host);
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, holder.data(), holder.size(), 0) != static_cast<ssize_t>(holder.size())) {
    // The lock holds without the note; only the refusal message of another run is poorer.
  }
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

namespace {

void remove_run_files(const fs::path& dir) {
  std::error_code error;
  for (const char* name : kRunFiles) {
    fs::remove(dir / name, error);
    if (error) {
      throw ConfigError(fmt::format("output.dir: cannot remove '{}' for --overwrite: {}",
                                    (dir / name).string(), error.message()));
    }
  }
}

// A new run may not mix its files with another run's.
void claim_directory(const fs::path& root, bool overwrite) {
  std::error_code error;
  if (overwrite) {
    remove_run_files(root);
    for (const fs::directory_entry& entry : fs::directory_iterator(root, error)) {
      const std::string name = entry.path().filename().string();
      if (!entry.is_directory() || !name.starts_with("sample-")) continue;
      remove_run_files(entry.path());
      fs::remove(entry.path(), error);  // only if now empty; what else is there stays
    }
    return;
  }
  for (const char* name : {"config.toml", "summary.json", "timeseries.csv", "checkpoint.bin"}) {
    if (fs::exists(root / name, error)) {
      throw ConfigError(fmt::format(
          "output.dir: '{}' already holds a run ({}): continue it with --resume {}, replace it "
          "with --overwrite, or choose another --out",
          root.string(), name, root.string()));
    }
  }
}

}  // namespace

void RunDirectory::claim(bool overwrite) const { claim_directory(dir_, overwrite); }

RunDirectory::RunDirectory(const Config& config)
    : config_(config), dir_(config.output.dir), hash_(config_hash(config)) {
  std::error_code error;
  fs::create_directories(dir_, error);
  if (error || !fs::is_directory(dir_)) {
    throw ConfigError(fmt::format("output.dir: cannot create directory '{}': {}", dir_.string(),
                                  error ? error.message() : "not a directory"));
  }
  lock_ = std::make_unique<DirectoryLock>(dir_);
  const auto samples = static_cast<int>(config.ensemble.samples);
  files_.resize(static_cast<std::size_t>(samples));
  for (int k = 0; k < samples; ++k) {
    file(k).dir = samples == 1 ? dir_ : dir_ / fmt::format("sample-{}", k);
    file(k).seed = config.system.seed + static_cast<std::uint64_t>(k);
  }
}

bool RunDirectory::any_resumed() const {
  return std::any_of(files_.begin(), files_.end(),
                     [](const SampleFiles& f) { return f.image.has_value(); });
}

void RunDirectory::write_config() const {
  write_file_atomically((dir_ / "config.toml").string(), to_toml(config_));
}

template <int D>
void RunDirectory::load_resume_points(const protocol::ShearRun& run) {
  const Step steps = protocol::total_steps(run);
  for (SampleFiles& sample : files_) {
    const std::string path = (sample.dir / "checkpoint.bin").string();
    if (!fs::exists(path)) continue;
    CheckpointImage image = load_checkpoint(path);
    check_checkpoint_config(image, config_);
    SampleCheckpoint& checkpoint = sample.checkpoint;
    const protocol::Packing<D> packing = checkpoint_packing<D>(image, checkpoint);
    auto fail = [&](const std::string& what) {
      throw CheckpointError(fmt::format("{}: {}", image.name, what));
    };
    if (checkpoint.seed != sample.seed) {
      fail(fmt::format("holds the sample of seed {}, expected seed {}", checkpoint.seed,
                       sample.seed));
    }
    if (packing.particles.size() != static_cast<std::size_t>(config_.system.n)) {
      fail(fmt::format("holds {} grains, the config {}", packing.particles.size(),
                       config_.system.n));
    }
    if (checkpoint.run.step > steps) {
      fail(fmt::format("is at step {}, past the run's {} steps", checkpoint.run.step, steps));
    }
    const std::string timeseries = (sample.dir / "timeseries.csv").string();
    const std::string prefix = read_prefix(timeseries, checkpoint.timeseries.bytes);
    if (fnv1a(prefix) != checkpoint.timeseries.hash) {
      throw CheckpointError(fmt::format(
          "{}: its first {} bytes differ from those the checkpoint recorded (edited, or another "
          "run's file)",
          timeseries, checkpoint.timeseries.bytes));
    }
    std::vector<protocol::OutputRow> rows = parse_rows(prefix, timeseries);
    if (static_cast<std::int64_t>(rows.size()) != checkpoint.rows) {
      fail(fmt::format("records {} rows, {} holds {}", checkpoint.rows, timeseries, rows.size()));
    }
    if (run.trajectory_every > 0) {
      const fs::path trajectory = sample.dir / "trajectory.xyz";
      std::error_code error;
      const auto size = fs::file_size(trajectory, error);
      if (error || static_cast<std::int64_t>(size) < checkpoint.trajectory.bytes) {
        throw CheckpointError(fmt::format("{}: shorter than the {} bytes the checkpoint recorded",
                                          trajectory.string(), checkpoint.trajectory.bytes));
      }
    }
    sample.rows = checkpoint.rows;
    sample.checkpoint_step = checkpoint.run.step;
    sample.resumed_rows = std::move(rows);
    sample.image = std::move(image);
  }
}

void RunDirectory::open_outputs(const protocol::ShearRun& run) {
  for (SampleFiles& sample : files_) {
    fs::create_directories(sample.dir);
    const std::string timeseries = (sample.dir / "timeseries.csv").string();
    const std::string trajectory = (sample.dir / "trajectory.xyz").string();
    const bool frictional = contact::law_has_friction(config_.contact.law);
    sample.timeseries = sample.image ? std::make_unique<TimeseriesWriter>(
                                           timeseries, sample.checkpoint.timeseries, frictional)
                                     : std::make_unique<TimeseriesWriter>(timeseries, frictional);
    if (run.trajectory_every > 0) {
      sample.trajectory =
          sample.image && fs::exists(trajectory)
              ? std::make_unique<AppendOnlyFile>(trajectory, sample.checkpoint.trajectory)
              : std::make_unique<AppendOnlyFile>(trajectory);
    }
  }
}

template <int D>
std::optional<protocol::ResumedSample<D>> RunDirectory::take_resume_point(int k) {
  SampleFiles& sample = file(k);
  if (!sample.image || !sample.resumed_rows) return std::nullopt;
  protocol::ResumedSample<D> resumed;
  resumed.packing = checkpoint_packing<D>(*sample.image, sample.checkpoint);
  resumed.preparation_s = sample.checkpoint.preparation_s;
  resumed.rows = std::move(*sample.resumed_rows);
  sample.resumed_rows.reset();
  resumed.restore = [this, k](protocol::Simulation<D>& simulation, protocol::RunState& state) {
    SampleFiles& restored = file(k);
    restore_checkpoint<D>(*restored.image, simulation, restored.checkpoint);
    state = restored.checkpoint.run;
    restored.image.reset();
  };
  return resumed;
}

void RunDirectory::write_row(int k, const protocol::OutputRow& row) {
  SampleFiles& sample = file(k);
  sample.timeseries->write(row);
  ++sample.rows;
}

void RunDirectory::write_frame(int k, const protocol::Frame& frame) {
  AppendOnlyFile& trajectory = *file(k).trajectory;
  trajectory.append(format_frame(frame));
  trajectory.flush();
}

void RunDirectory::record_preparation(int k, const protocol::SampleResult& prepared) {
  file(k).checkpoint.relaxation = prepared.relaxation;
  file(k).checkpoint.preparation_s = prepared.preparation_s;
}

template <int D>
void RunDirectory::save_checkpoint(int k, protocol::Simulation<D>& simulation,
                                   const protocol::RunState& state) {
  SampleFiles& sample = file(k);
  SampleCheckpoint& checkpoint = sample.checkpoint;
  sample.timeseries->flush();
  checkpoint.run = state;
  checkpoint.rows = sample.rows;
  checkpoint.timeseries = sample.timeseries->mark();
  if (sample.trajectory) {
    sample.trajectory->sync();
    checkpoint.trajectory = sample.trajectory->mark();
  }
  checkpoint.seed = sample.seed;
  checkpoint.box_length.assign(simulation.boundary.box().length.begin(),
                               simulation.boundary.box().length.end());
  write_file_atomically(checkpoint_path(k), encode_checkpoint<D>(hash_, checkpoint, simulation));
  sample.checkpoint_step = state.step;
}

void RunDirectory::sync() {
  for (SampleFiles& sample : files_) {
    if (sample.timeseries) sample.timeseries->flush();
    if (sample.trajectory) sample.trajectory->sync();
  }
}

void RunDirectory::write_mean_timeseries(const std::vector<protocol::OutputRow>& rows) const {
  TimeseriesWriter writer((dir_ / "timeseries.csv").string(),
                          contact::law_has_friction(config_.contact.law));
  for (const protocol::OutputRow& row : rows) writer.write(row);
  writer.flush();
}

template void RunDirectory::load_resume_points<2>(const protocol::ShearRun&);
template void RunDirectory::load_resume_points<3>(const protocol::ShearRun&);
template std::optional<protocol::ResumedSample<2>> RunDirectory::take_resume_point<2>(int);
template std::optional<protocol::ResumedSample<3>> RunDirectory::take_resume_point<3>(int);
template void RunDirectory::save_checkpoint<2>(int, protocol::Simulation<2>&,
                                               const protocol::RunState&);
template void RunDirectory::save_checkpoint<3>(int, protocol::Simulation<3>&,
                                               const protocol::RunState&);

}  // namespace granrheo::io
