#include "cli/run_command.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>

#include "analysis/lissajous.hpp"
#include "cli/setup.hpp"
#include "cli/signals.hpp"
#include "io/checkpoint.hpp"
#include "io/config.hpp"
#include "io/durable_file.hpp"
#include "io/rheology_report.hpp"
#include "io/summary.hpp"
#include "io/timeseries.hpp"
#include "io/trajectory.hpp"
#include "protocol/ensemble.hpp"
#include "protocol/oscillatory_run.hpp"
#include "protocol/preparation.hpp"

namespace granrheo::cli {

namespace {

constexpr const char* kVersion = GRANRHEO_VERSION;

io::Config resolve_config(const RunOptions& options) {
  if (options.resume_dir) {
    if (options.config_path) {
      throw io::ConfigError("--resume: the config is DIR/config.toml; drop the CONFIG argument");
    }
    if (options.output_dir && *options.output_dir != *options.resume_dir) {
      throw io::ConfigError("--resume: the run continues in its own directory; drop --out");
    }
    if (options.overwrite) throw io::ConfigError("--resume and --overwrite exclude each other");
  }
  io::Config config =
      options.resume_dir
          ? io::load_config_file(
                (std::filesystem::path(*options.resume_dir) / "config.toml").string())
      : options.config_path ? io::load_config_file(*options.config_path)
                            : io::Config{};
  for (const std::string& assignment : options.overrides) io::apply_override(config, assignment);
  if (options.resume_dir) {
    config.output.dir = *options.resume_dir;
  } else if (options.output_dir) {
    config.output.dir = *options.output_dir;
  }
  io::validate(config);
  if (config.output.checkpoint_every < 0) {
    throw io::ConfigError(fmt::format(
        "output.checkpoint_every: expected checkpoint_every >= 0 (0: none by step count), got {}",
        config.output.checkpoint_every));
  }
  if (!(config.output.checkpoint_interval_s >= 0.0)) {
    throw io::ConfigError(fmt::format(
        "output.checkpoint_interval_s: expected a time >= 0 s (0: none by time), got {}",
        config.output.checkpoint_interval_s));
  }
  return config;
}

// A single sample below this many grains runs on one thread unless told otherwise. With one
// OpenMP region per step (docs/performance.md), two threads on the 2-core development machine
// ran the default job (3D, N = 4000) at 1.32x one thread and 2D N = 4000 at 1.18x; 3D N = 2000
// broke even, N = 1000 ran at 0.78x and N = 500 at 0.62x (the step's barriers then outweigh
// the work shared). Measured on 2 cores only: on a host with many more, threads beyond a
// phase's task count (four at N = 4000 in 3D) only wait at the barriers.
constexpr std::int64_t kOneThreadBelowGrains = 3000;

// --threads N if given; else OMP_NUM_THREADS if set; else all cores, or one for a single small
// sample (an ensemble runs one sample per core). The output is the same bits for any choice.
void set_threads(const io::Config& config, int requested) {
  if (requested > 0) {
    omp_set_num_threads(requested);
  } else if (std::getenv("OMP_NUM_THREADS") == nullptr && config.ensemble.samples == 1 &&
             config.system.n < kOneThreadBelowGrains) {
    omp_set_num_threads(1);
  }
}

// The neighbor list needs a box edge of at least two cell widths, 2 * 1.5 (sigma_max + skin)
// along x (VerletList::cell_width); a smaller system is a bad input, reported before any file
// is created.
void check_system_size(const io::Config& config) {
  const protocol::PackingSpec spec = packing_spec(config);
  const double side = protocol::packing_box_side(spec, config.system.dimension);
  double largest = 0.0;
  for (double diameter : spec.diameters) largest = std::max(largest, diameter);
  const double needed = 3.0 * (largest + config.neighbor.skin);
  if (side < needed) {
    throw io::ConfigError(fmt::format(
        "system.n: {} grains at phi = {} fill a box of edge {:.3g}, but the neighbor list needs "
        "an edge of at least {:.3g}; use more grains",
        config.system.n, config.system.phi, side, needed));
  }
  // Lab-frame positions of order the box edge keep about 16 digits: beyond 1e8 diameters the
  // contact geometry (overlaps ~1e-3 of a diameter) would be lost in round-off.
  if (side > 1e8 * largest) {
    throw io::ConfigError(fmt::format(
        "system.phi: {} grains at phi = {:.3g} spread over a box of edge {:.3g}, more than 1e8 "
        "diameters: positions would lose the contact geometry; use a larger phi",
        config.system.n, config.system.phi, side));
  }
}

// Progress on stderr, throttled to a few updates per second; only on a terminal.
class ProgressLine {
 public:
  explicit ProgressLine(bool enabled) : enabled_(enabled) {}

  void update(const protocol::Progress& progress, double total_cycles) {
    if (!enabled_ || progress.elapsed_s < next_update_s_) return;
    next_update_s_ = progress.elapsed_s + 0.25;
    const double fraction = static_cast<double>(progress.step) /
                            static_cast<double>(std::max<Step>(1, progress.total_steps));
    const double rate =
        progress.elapsed_s > 0
            ? static_cast<double>(progress.step - progress.first_step) / progress.elapsed_s
            : 0.0;
    const double eta_s = rate > 0 ? (progress.total_steps - progress.step) / rate : 0.0;
    fmt::print(stderr, "\r  {:5.1f}%  cycle {:.2f}/{:g}  {:.0f} steps/s  ETA {:.0f} s   ",
               100.0 * fraction, progress.cycle, total_cycles, rate, eta_s);
    shown_ = true;
  }

  void finish() {
    if (shown_) fmt::print(stderr, "\n");
  }

 private:
  bool enabled_;
  bool shown_ = false;
  double next_update_s_ = 2.0;  // runs shorter than a couple of seconds stay silent
};

// The integrator's stability check (integrate/stability.hpp): c dt of the stiffest contact mode
// against the scheme's limit, on the configuration where this session started (`step`: 0, or
// the checkpoint's on a resume).
nlohmann::json stability_json(const StabilityCheck& check, Step step) {
  return {{"step", step},
          {"verdict", check.verdict()},
          {"contacts", check.spectrum.contacts},
          {"power_iterations", check.spectrum.iterations},
          {"eigenvalue_lower_bound", check.spectrum.lower},
          {"eigenvalue_upper_bound", check.spectrum.upper},
          {"upper_bound_valid", check.upper_bound_valid},
          {"eigenvalue_limit", check.eigenvalue_limit},
          {"damping_dt_lower_bound", check.damping_dt_lower},
          {"damping_dt_upper_bound", check.damping_dt_upper},
          {"damping_dt_limit", check.damping_dt_limit},
          {"damping_dt_limit_one_correction", check.damping_dt_limit_one_correction},
          {"largest_stable_dt_estimate", check.largest_stable_dt}};
}

// A lower bound printed rounded down (and an upper one rounded up), to three decimals; the
// 1e-9 keeps a value within round-off of a decimal from moving a step.
std::string rounded_down(double value) {
  return fmt::format("{:.3f}", std::floor(value * 1e3 + 1e-9) / 1e3);
}
std::string rounded_up(double value) {
  return fmt::format("{:.3f}", std::ceil(value * 1e3 - 1e-9) / 1e3);
}

std::string stability_message(const StabilityCheck& check, int velocity_corrections) {
  const std::string verdict = check.verdict();
  if (verdict == "unstable") {
    // The default, one correction, is suggested; its limit at this dt is in the check.
    const std::string other_scheme =
        velocity_corrections != 1 && check.damping_dt_lower < check.damping_dt_limit_one_correction
            ? "integrator.velocity_corrections = 1 (stable up to c dt = " +
                  rounded_down(check.damping_dt_limit_one_correction) + ") or "
            : "";
    return fmt::format(
        "the integrator is unstable on this packing: its stiffest contact mode has c dt >= {} "
        "(eta lambda dt / m, lambda >= {} from {} contacts), and the scheme with "
        "velocity_corrections = {} amplifies every mode above c dt = {}: such a run heats the "
        "packing, the more the further beyond the limit (docs/physics.md). Use {}integrator.dt "
        "< {} (at most: the bound on lambda is a lower one)",
        rounded_down(check.damping_dt_lower), rounded_down(check.spectrum.lower),
        check.spectrum.contacts, velocity_corrections, rounded_down(check.damping_dt_limit),
        other_scheme, rounded_down(check.largest_stable_dt));
  }
  return fmt::format(
      "stability {}: stiffest contact mode c dt = {} to {}, the scheme's limit with "
      "velocity_corrections = {} is {}",
      verdict, rounded_down(check.damping_dt_lower),
      check.upper_bound_valid ? rounded_up(check.damping_dt_upper) : "unknown",
      velocity_corrections, rounded_down(check.damping_dt_limit));
}

// Rheology of each sample and of the ensemble mean: analysis.csv, lissajous.csv, summary.json.
void write_rheology(const std::filesystem::path& dir, const io::Config& config,
                    const protocol::ShearRun& run,
                    const std::vector<protocol::SampleResult>& samples,
                    const std::vector<protocol::OutputRow>& mean, nlohmann::json& summary) {
  const io::MeasuredWindow window = io::measured_window(run);
  std::vector<std::string> labels;
  std::vector<nlohmann::json> analyses;
  std::vector<analysis::Series> series;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (!samples[k].error.empty()) continue;
    series.push_back(io::to_series(samples[k].rows, run));
    if (samples.size() > 1) {
      labels.push_back(fmt::format("sample-{}", k));
      analyses.push_back(io::analyse_series(series.back(), window));
    }
  }
  labels.push_back("ensemble");
  analyses.push_back(io::analyse_series(io::to_series(mean, run), window));
  io::write_analysis_csv((dir / "analysis.csv").string(), labels, analyses);
  summary["analysis"] = {{"measured_cycles", window.cycles},
                         {"t_begin", window.t_begin},
                         {"t_end", window.t_end},
                         {"ensemble", analyses.back()}};
  if (samples.size() > 1) {
    summary["analysis"]["samples"] =
        std::vector<nlohmann::json>(analyses.begin(), analyses.end() - 1);
  }
  if (window.cycles >= 1 && !series.empty()) {
    io::write_lissajous_csv((dir / "lissajous.csv").string(),
                            analysis::phase_bins(series, window.t_begin, window.t_end,
                                                 static_cast<int>(config.analysis.phase_bins)));
  }
}

// Per-sample bookkeeping of checkpoints: where the sample's files are, what its checkpoint
// holds on a resume, and what the next checkpoint must record.
template <int D>
struct SampleFiles {
  std::filesystem::path dir;
  std::uint64_t seed = 0;
  std::optional<io::CheckpointImage> image;  // a resumed sample's checkpoint, until restored
  std::optional<protocol::ResumedSample<D>> resumed;
  io::SampleCheckpoint checkpoint;  // resumed: the loaded one; then the last one written
  Step checkpoint_step = -1;        // step of the last valid checkpoint on disk, -1: none
  std::int64_t rows = 0;
  std::unique_ptr<io::TimeseriesWriter> timeseries;
  std::unique_ptr<io::AppendOnlyFile> trajectory;

  std::string checkpoint_path() const { return (dir / "checkpoint.bin").string(); }
};

// Loads and checks every checkpoint of a resumed run before any file is touched; throws
// io::CheckpointError or io::OutputError naming the problem.
template <int D>
void load_resume_points(std::vector<SampleFiles<D>>& files, const io::Config& config,
                        const protocol::ShearRun& run) {
  namespace fs = std::filesystem;
  const Step steps = protocol::total_steps(run);
  for (SampleFiles<D>& sample : files) {
    if (!fs::exists(sample.checkpoint_path())) continue;
    io::CheckpointImage image = io::load_checkpoint(sample.checkpoint_path());
    io::check_checkpoint_config(image, config);
    io::SampleCheckpoint& checkpoint = sample.checkpoint;
    protocol::Packing<D> packing = io::checkpoint_packing<D>(image, checkpoint);
    auto fail = [&](const std::string& what) {
      throw io::CheckpointError(fmt::format("{}: {}", image.name, what));
    };
    if (checkpoint.seed != sample.seed) {
      fail(fmt::format("holds the sample of seed {}, expected seed {}", checkpoint.seed,
                       sample.seed));
    }
    if (packing.particles.size() != static_cast<std::size_t>(config.system.n)) {
      fail(
          fmt::format("holds {} grains, the config {}", packing.particles.size(), config.system.n));
    }
    if (checkpoint.run.step > steps) {
      fail(fmt::format("is at step {}, past the run's {} steps", checkpoint.run.step, steps));
    }
    const std::string timeseries = (sample.dir / "timeseries.csv").string();
    const std::string prefix = io::read_prefix(timeseries, checkpoint.timeseries.bytes);
    if (io::fnv1a(prefix) != checkpoint.timeseries.hash) {
      throw io::CheckpointError(fmt::format(
          "{}: its first {} bytes differ from those the checkpoint recorded (edited, or another "
          "run's file)",
          timeseries, checkpoint.timeseries.bytes));
    }
    std::vector<protocol::OutputRow> rows = io::parse_rows(prefix, timeseries);
    if (static_cast<std::int64_t>(rows.size()) != checkpoint.rows) {
      fail(fmt::format("records {} rows, {} holds {}", checkpoint.rows, timeseries, rows.size()));
    }
    if (run.trajectory_every > 0) {
      const fs::path trajectory = sample.dir / "trajectory.xyz";
      std::error_code error;
      const auto size = fs::file_size(trajectory, error);
      if (error || static_cast<std::int64_t>(size) < checkpoint.trajectory.bytes) {
        throw io::CheckpointError(
            fmt::format("{}: shorter than the {} bytes the checkpoint "
                        "recorded",
                        trajectory.string(), checkpoint.trajectory.bytes));
      }
    }
    sample.rows = checkpoint.rows;
    sample.checkpoint_step = checkpoint.run.step;
    sample.resumed =
        protocol::ResumedSample<D>{std::move(packing), checkpoint.preparation_s, std::move(rows)};
    sample.image = std::move(image);
  }
}

template <int D>
int run_dimension(const io::Config& config, const RunOptions& options) {
  namespace fs = std::filesystem;
  const fs::path dir = config.output.dir;
  const bool chatty = !options.quiet && isatty(fileno(stderr));
  auto say = [&](const std::string& line) {
    if (!options.quiet) fmt::print(stderr, "{}\n", line);
  };
  const int samples = static_cast<int>(config.ensemble.samples);
  const protocol::PackingSpec spec = packing_spec(config);
  const protocol::ShearRun run = shear_run(config);
  const Step steps = protocol::total_steps(run);
  const std::uint64_t hash = io::config_hash(config);

  // One set of files per sample: the top level for a single sample, sample-K/ for an ensemble
  // (the top level then holds the ensemble mean, written at the end).
  std::vector<SampleFiles<D>> files(static_cast<std::size_t>(samples));
  for (int k = 0; k < samples; ++k) {
    files[static_cast<std::size_t>(k)].dir = samples == 1 ? dir : dir / fmt::format("sample-{}", k);
    files[static_cast<std::size_t>(k)].seed = spec.seed + static_cast<std::uint64_t>(k);
  }
  if (options.resume_dir) {
    try {
      load_resume_points<D>(files, config, run);
    } catch (const std::runtime_error& problem) {  // CheckpointError, OutputError
      fmt::print(stderr, "granrheo: error: {}; nothing was changed\n", problem.what());
      return 2;
    }
  }
  const bool any_resumed =
      std::any_of(files.begin(), files.end(), [](const auto& f) { return f.resumed.has_value(); });
  say(fmt::format(
      "granrheo: {} sample{} of {} grains in {}D at phi = {} (seed {}), gamma0 = {}, "
      "omega = {}, {} cycles = {} steps -> {}",
      samples, samples > 1 ? "s" : "", config.system.n, D, config.system.phi, config.system.seed,
      config.shear.gamma0, config.shear.omega, config.shear.cycles, steps, dir.string()));
  if (options.resume_dir) {
    say(any_resumed
            ? fmt::format(
                  "granrheo: resuming from step {}{}",
                  files.front().checkpoint_step >= 0 ? files.front().checkpoint_step : Step{0},
                  samples > 1 ? " (sample 0)" : "")
            : fmt::format("granrheo: no checkpoint in {}: starting from step 0", dir.string()));
  }
  for (SampleFiles<D>& sample : files) {
    fs::create_directories(sample.dir);
    const std::string timeseries = (sample.dir / "timeseries.csv").string();
    const std::string trajectory = (sample.dir / "trajectory.xyz").string();
    if (sample.resumed) {
      sample.timeseries =
          std::make_unique<io::TimeseriesWriter>(timeseries, sample.checkpoint.timeseries);
    } else {
      sample.timeseries = std::make_unique<io::TimeseriesWriter>(timeseries);
    }
    if (run.trajectory_every > 0) {
      sample.trajectory =
          sample.resumed && fs::exists(trajectory)
              ? std::make_unique<io::AppendOnlyFile>(trajectory, sample.checkpoint.trajectory)
              : std::make_unique<io::AppendOnlyFile>(trajectory);
    }
  }

  // A checkpoint of sample k: its outputs are synced first, so that the lengths it records are
  // on disk; the file replaces the previous checkpoint atomically.
  auto save = [&](int k, protocol::Simulation<D>& simulation, const protocol::RunState& state) {
    SampleFiles<D>& sample = files[static_cast<std::size_t>(k)];
    io::SampleCheckpoint& checkpoint = sample.checkpoint;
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
    io::write_file_atomically(
        sample.checkpoint_path(),
        io::encode_checkpoint<D>(hash, checkpoint, simulation.particles, simulation.list));
    sample.checkpoint_step = state.step;
  };
  protocol::EnsembleCheckpointing<D> checkpointing;
  checkpointing.stop = &stop_signal();
  checkpointing.resume = [&](int k) {
    return std::move(files[static_cast<std::size_t>(k)].resumed);
  };
  checkpointing.hooks = [&](int k, bool resumed) {
    protocol::Checkpointing<D> hooks;
    hooks.stop = &stop_signal();
    hooks.save = [&save, k](protocol::Simulation<D>& simulation, const protocol::RunState& state) {
      save(k, simulation, state);
    };
    if (resumed) {
      hooks.restore = [&files, k](protocol::Simulation<D>& simulation, protocol::RunState& state) {
        SampleFiles<D>& sample = files[static_cast<std::size_t>(k)];
        io::restore_checkpoint<D>(*sample.image, simulation, sample.checkpoint);
        state = sample.checkpoint.run;
        sample.image.reset();
      };
    }
    return hooks;
  };
  protocol::SampleFrameSink frames;
  if (run.trajectory_every > 0) {
    frames = [&](int k, const protocol::Frame& frame) {
      io::AppendOnlyFile& trajectory = *files[static_cast<std::size_t>(k)].trajectory;
      trajectory.append(io::format_frame(frame));
      trajectory.flush();
    };
  }
  ProgressLine progress_line(chatty);
  const auto wall_start = std::chrono::steady_clock::now();
  const std::vector<protocol::SampleResult> results = protocol::run_ensemble<D>(
      spec, run, samples,
      [&](int k, const protocol::OutputRow& row) {
        SampleFiles<D>& sample = files[static_cast<std::size_t>(k)];
        sample.timeseries->write(row);
        ++sample.rows;
      },
      [&](int k, const protocol::SampleResult& prepared) {
        SampleFiles<D>& sample = files[static_cast<std::size_t>(k)];
        sample.checkpoint.relaxation = prepared.relaxation;
        sample.checkpoint.preparation_s = prepared.preparation_s;
        if (k == 0 && !sample.image) {
          say(fmt::format("granrheo: FIRE {} after {} iterations, residual force {:.2e}, {:.1f} s",
                          prepared.relaxation.converged ? "converged" : "stopped",
                          prepared.relaxation.iterations, prepared.relaxation.max_force,
                          prepared.preparation_s));
        }
      },
      [&](const protocol::Progress& progress) {
        progress_line.update(progress, config.shear.cycles);
      },
      frames, checkpointing,
      [&](int k, const StabilityCheck& check) {
        const std::string message = stability_message(check, run.velocity_corrections);
        if (std::string(check.verdict()) == "unstable") {
          fmt::print(stderr, "granrheo: warning: sample with seed {}: {}\n",
                     spec.seed + static_cast<std::uint64_t>(k), message);
        } else if (k == 0) {
          say(fmt::format("granrheo: {}", message));
        }
      });
  progress_line.finish();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  for (SampleFiles<D>& sample : files) {
    sample.timeseries->flush();
    if (sample.trajectory) sample.trajectory->sync();
  }

  int failed = 0;
  for (std::size_t k = 0; k < results.size(); ++k) {
    const protocol::SampleResult& result = results[k];
    if (result.error.empty()) continue;
    ++failed;
    const Step valid = files[k].checkpoint_step;
    fmt::print(stderr, "granrheo: error: sample with seed {}: {}{}\n", result.seed, result.error,
               valid >= 0 ? fmt::format("; the checkpoint at step {} in {} is valid: once the "
                                        "cause is fixed, continue with granrheo run --resume {}",
                                        valid, files[k].dir.string(), dir.string())
                          : std::string());
  }
  const bool interrupted = std::any_of(results.begin(), results.end(), [](const auto& result) {
    return result.error.empty() && result.stats.interrupted;
  });
  if (interrupted) {
    const int signal = stop_signal().load();
    std::string where;
    for (std::size_t k = 0; k < results.size(); ++k) {
      if (!where.empty()) where += ", ";
      where += files[k].checkpoint_step >= 0 ? fmt::format("{}", files[k].checkpoint_step)
                                             : std::string("not started");
    }
    fmt::print(stderr,
               "granrheo: stopped by {} at step {} of {}; checkpoint written to {}; continue "
               "with: granrheo run --resume {}\n",
               signal_name(signal), where, steps,
               samples == 1 ? files.front().checkpoint_path() : (dir / "sample-*").string(),
               dir.string());
    return failed > 0 ? 1 : stop_exit_code(signal);
  }

  nlohmann::json summary;
  summary["granrheo_version"] = kVersion;
  summary["config"] = io::config_to_json(config);
  summary["dimension"] = D;
  summary["n"] = config.system.n;
  summary["box_length"] = protocol::packing_box_side(spec, D);
  summary["threads"] = omp_get_max_threads();
  summary["samples"] = samples;
  summary["wall_time_total_s"] = wall_s;
  summary["resumed_from_step"] = results.front().stats.first_step;
  double shear_time_s = 0.0;
  std::vector<nlohmann::json> per_sample;
  for (const protocol::SampleResult& result : results) {
    shear_time_s = std::max(shear_time_s, result.stats.wall_time_s);
    per_sample.push_back(
        {{"seed", result.seed},
         {"status", result.error.empty() ? "completed" : "failed"},
         {"error", result.error},
         {"preparation",
          {{"iterations", result.relaxation.iterations},
           {"max_force", result.relaxation.max_force},
           {"converged", result.relaxation.converged},
           {"wall_time_s", result.preparation_s}}},
         {"steps", result.stats.steps},
         {"wall_time_s", result.stats.wall_time_s},
         {"neighbor_builds", result.stats.neighbor_builds},
         {"S_max_last_cycle", result.stats.shear_stress_max_last_cycle},
         {"S_min_last_cycle", result.stats.shear_stress_min_last_cycle},
         {"stability", stability_json(result.stats.stability, result.stats.first_step)}});
  }
  summary["status"] = failed == 0 ? "completed" : "failed";
  summary["sample_results"] = per_sample;
  summary["preparation"] = per_sample.front()["preparation"];
  // The sample whose stiffest mode lies closest to (or furthest beyond) the limit.
  std::size_t worst = 0;
  auto margin = [&](std::size_t k) {
    const StabilityCheck& check = results[k].stats.stability;
    return check.checked && check.eigenvalue_limit > 0.0
               ? check.spectrum.lower / check.eigenvalue_limit
               : -1.0;
  };
  for (std::size_t k = 1; k < results.size(); ++k) {
    if (margin(k) > margin(worst)) worst = k;
  }
  summary["stability"] = per_sample[worst]["stability"];
  summary["stability"]["seed"] = results[worst].seed;
  // Throughput of the time stepping (preparation excluded), all samples together.
  const double particle_steps = static_cast<double>(steps) * static_cast<double>(config.system.n) *
                                static_cast<double>(samples - failed);
  summary["steps"] = steps;
  summary["wall_time_s"] = shear_time_s;
  summary["steps_per_s"] = shear_time_s > 0 ? steps / shear_time_s : 0.0;
  summary["particle_steps_per_s"] = shear_time_s > 0 ? particle_steps / shear_time_s : 0.0;
  summary["neighbor_builds"] = results.front().stats.neighbor_builds;

  const std::vector<protocol::OutputRow> mean = protocol::ensemble_mean(results);
  if (samples > 1 && !mean.empty()) {
    io::TimeseriesWriter mean_writer((dir / "timeseries.csv").string());
    for (const protocol::OutputRow& row : mean) mean_writer.write(row);
    mean_writer.flush();
  }
  double s_max = -std::numeric_limits<double>::infinity();
  double s_min = std::numeric_limits<double>::infinity();
  const double last_cycle_start = (run.cycles - 1.0) * run.strain.period();
  for (const protocol::OutputRow& row : mean) {
    if (row.t < last_cycle_start) continue;
    s_max = std::max(s_max, row.stress.shear_stress);
    s_min = std::min(s_min, row.stress.shear_stress);
  }
  summary["S_max_last_cycle"] = s_max;
  summary["S_min_last_cycle"] = s_min;
  if (!mean.empty()) write_rheology(dir, config, run, results, mean, summary);
  io::write_json((dir / "summary.json").string(), summary);
  if (failed == 0) {
    const auto& ensemble = summary["analysis"]["ensemble"];
    say(
        fmt::format("granrheo: {} steps in {:.1f} s ({:.0f} steps/s, {:.2e} particle-steps/s); "
                    "S in last cycle [{:.4g}, {:.4g}]",
                    steps, shear_time_s, summary["steps_per_s"].get<double>(),
                    summary["particle_steps_per_s"].get<double>(), s_min, s_max));
    if (ensemble.value("cycles", 0) > 0) {
      say(
          fmt::format("granrheo: over {} measured cycle(s): G' = {:.4g}, G'' = {:.4g}, "
                      "Kelvin-Voigt G = {:.4g}, eta = {:.4g} (R^2 = {:.3f})",
                      ensemble["cycles"].get<int>(), ensemble["G_storage"].get<double>(),
                      ensemble["G_loss"].get<double>(), ensemble["kv_G"].get<double>(),
                      ensemble["kv_eta"].get<double>(), ensemble["kv_r2"].get<double>()));
    }
    say(fmt::format("granrheo: wrote {}", (dir / "timeseries.csv").string()));
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace

int run_command(const RunOptions& options) {
  namespace fs = std::filesystem;
  io::Config config;
  try {
    config = resolve_config(options);
    check_system_size(config);
    set_threads(config, options.threads);
    if (config.output.every == 0) {
      config.output.every = protocol::auto_output_every(shear_run(config));
    }
    const std::string dir = config.output.dir;
    if (!options.resume_dir) claim_output_directory(dir, options.overwrite);
    if (!create_output_directory(dir)) return 2;
    check_output_space(dir, estimated_output_bytes(config, shear_run(config)));
    if (!options.resume_dir) {
      io::write_file_atomically((fs::path(dir) / "config.toml").string(), io::to_toml(config));
    }
  } catch (const io::ConfigError& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  } catch (const io::OutputError& error) {
    fmt::print(stderr, "granrheo: error: output.dir: {}\n", error.what());
    return 2;
  }
  install_stop_handlers();
  try {
    return config.system.dimension == 2 ? run_dimension<2>(config, options)
                                        : run_dimension<3>(config, options);
  } catch (const std::exception& failure) {
    fmt::print(stderr, "granrheo: error: {}\n", failure.what());
    return 1;
  }
}

}  // namespace granrheo::cli
