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
#include <variant>

#include "cli/setup.hpp"
#include "cli/signals.hpp"
#include "io/checkpoint.hpp"
#include "io/config.hpp"
#include "io/durable_file.hpp"
#include "io/packing_file.hpp"
#include "io/rheology_report.hpp"
#include "io/run_directory.hpp"
#include "io/summary.hpp"
#include "io/timeseries.hpp"
#include "io/trajectory.hpp"
#include "protocol/duties.hpp"
#include "protocol/ensemble.hpp"
#include "protocol/preparation.hpp"
#include "protocol/run_driver.hpp"

namespace granrheo::cli {

namespace {

// A run stopped by --stop-at-step: complete up to there, resumable.
constexpr int kBudgetExitCode = 3;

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

// Progress on stderr, throttled to a few updates per second; only on a terminal.
class ProgressLine {
 public:
  explicit ProgressLine(bool enabled) : enabled_(enabled) {}

  void update(const protocol::Progress& progress) {
    if (!enabled_ || progress.elapsed_s < next_update_s_) return;
    next_update_s_ = progress.elapsed_s + 0.25;
    const double fraction = static_cast<double>(progress.step) /
                            static_cast<double>(std::max<Step>(1, progress.total_steps));
    const double rate =
        progress.elapsed_s > 0
            ? static_cast<double>(progress.step - progress.first_step) / progress.elapsed_s
            : 0.0;
    const double eta_s = rate > 0 ? (progress.total_steps - progress.step) / rate : 0.0;
    fmt::print(stderr, "\r  {:5.1f}%  t = {:.6g}  {:.0f} steps/s  ETA {:.0f} s   ",
               100.0 * fraction, progress.t, rate, eta_s);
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
  if (check.frictional_amplified()) {
    std::string remedy;
    if (check.frictional_stable_corrections > 0) {
      remedy = fmt::format("integrator.velocity_corrections = {} (the fewest that are stable here)",
                           check.frictional_stable_corrections);
    } else if (check.frictional_stable_corrections == StabilityCheck::kNoneStable) {
      remedy = "a smaller integrator.dt (no number of corrections up to 8 is stable)";
    } else {
      remedy = "more integrator.velocity_corrections or a smaller integrator.dt";
    }
    return fmt::format(
        "the integrator is unstable on this packing's frictional modes: with "
        "velocity_corrections = {} the linearised step, every contact sticking, grows by {:.4f} "
        "per step. Coulomb sliding caps the growth, so the run need not blow up, but its "
        "contacts slide where they should stick and its stress is wrong (docs/friction.md). "
        "Use {}",
        velocity_corrections, check.frictional_growth, remedy);
  }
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
  if (check.frictional) {
    return fmt::format(
        "stability {}: with velocity_corrections = {} the linearised frictional step (every "
        "contact sticking, {} contacts) grows by {:.4f} per step, below the threshold {}",
        verdict, velocity_corrections, check.spectrum.contacts, check.frictional_growth,
        kFrictionalAmplified);
  }
  return fmt::format(
      "stability {}: stiffest contact mode c dt = {} to {}, the scheme's limit with "
      "velocity_corrections = {} is {}",
      verdict, rounded_down(check.damping_dt_lower),
      check.upper_bound_valid ? rounded_up(check.damping_dt_upper) : "unknown",
      velocity_corrections, rounded_down(check.damping_dt_limit));
}

// What the run is, in one line.
std::string describe_protocol(const io::Config& config) {
  const io::ShearConfig& shear = config.shear;
  const std::string& protocol = shear.protocol;
  if (protocol == "steady") {
    return fmt::format("steady, rate = {}, strain = {}", shear.rate, shear.strain);
  }
  if (protocol == "relaxation") {
    return fmt::format("relaxation, gamma0 = {} over {}, held {}", shear.gamma0, shear.ramp_time,
                       shear.duration);
  }
  if (protocol == "amplitude-sweep") {
    return fmt::format(
        "amplitude sweep, gamma0 = {} ... {} ({} points), omega = {}, {} cycles each",
        shear.gamma0_min, shear.gamma0_max, shear.points, shear.omega, shear.cycles);
  }
  if (protocol == "frequency-sweep") {
    return fmt::format(
        "frequency sweep, omega = {} ... {} ({} points), gamma0 = {}, {} cycles each",
        shear.omega_max, shear.omega_min, shear.points, shear.gamma0, shear.cycles);
  }
  return fmt::format("gamma0 = {}, omega = {}, {} cycles", shear.gamma0, shear.omega, shear.cycles);
}

// The duties of sample k's run (protocol/duties.hpp): stop, checkpoints, frames, stability,
// progress (sample 0), the blow-up guard and the rows to its timeseries.csv.
template <int D>
protocol::RunDuties<D> sample_duties(int k, io::RunDirectory& directory,
                                     const protocol::ShearRun& run, const RunOptions& options,
                                     ProgressLine& progress_line, bool say_stability) {
  protocol::RunDuties<D> duties;
  duties.push_back(
      std::make_unique<protocol::StopRequest<D>>(&stop_signal(), options.stop_at_step));
  duties.push_back(std::make_unique<protocol::Checkpoints<D>>(
      run.checkpoint_every, run.checkpoint_interval_s,
      [&directory, k](protocol::Simulation<D>& simulation, const protocol::RunState& state) {
        directory.save_checkpoint<D>(k, simulation, state);
      }));
  if (run.trajectory_every > 0) {
    duties.push_back(std::make_unique<protocol::Frames<D>>(
        run.trajectory_every,
        [&directory, k](const protocol::Frame& frame) { directory.write_frame(k, frame); }));
  }
  duties.push_back(std::make_unique<protocol::StabilityWatch<D>>(
      run.stability_recheck_builds, [&run, k, say_stability, &options, first = true](
                                        const StabilityCheck& check, Step step) mutable {
        // The first check of sample 0 is reported; later ones only when they find the scheme
        // unstable (the contact network rearranged into a stiffer one).
        const std::string message = stability_message(check, run.velocity_corrections);
        if (std::string(check.verdict()) == "unstable") {
          fmt::print(stderr, "granrheo: warning: sample {} at step {}: {}\n", k, step, message);
        } else if (first && k == 0 && say_stability && !options.quiet) {
          fmt::print(stderr, "granrheo: {}\n", message);
        }
        first = false;
      }));
  if (k == 0) {
    const Step steps = protocol::total_steps(run);
    duties.push_back(std::make_unique<protocol::ProgressReport<D>>(
        std::max<Step>(1, steps / 200),
        [&progress_line](const protocol::Progress& progress) { progress_line.update(progress); }));
  }
  duties.push_back(std::make_unique<protocol::BlowUpGuard<D>>());
  duties.push_back(std::make_unique<protocol::RowSink<D>>(
      [&directory, k](const protocol::OutputRow& row) { directory.write_row(k, row); }));
  return duties;
}

// The grains of system.packing, read and checked before anything is written, and how long
// reading them took (the sample's preparation time).
struct GivenPacking {
  std::variant<std::monostate, io::LoadedPacking<2>, io::LoadedPacking<3>> grains;
  double read_s = 0.0;
};

template <int D>
void load_given_packing(const io::Config& config, GivenPacking& given) {
  const auto start = std::chrono::steady_clock::now();
  given.grains = io::load_packing<D>(config);
  given.read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

template <int D>
int run_dimension(const io::Config& config, const RunOptions& options, io::RunDirectory& directory,
                  GivenPacking& given) {
  namespace fs = std::filesystem;
  const fs::path dir = directory.dir();
  const bool chatty = !options.quiet && isatty(fileno(stderr));
  auto say = [&](const std::string& line) {
    if (!options.quiet) fmt::print(stderr, "{}\n", line);
  };
  const int samples = directory.samples();
  const protocol::PackingSpec spec = packing_spec(config);
  const protocol::ShearRun run = shear_run(config);
  const Step steps = protocol::total_steps(run);

  if (options.resume_dir) {
    try {
      directory.load_resume_points<D>(run);
    } catch (const std::runtime_error& problem) {  // CheckpointError, OutputError
      fmt::print(stderr, "granrheo: error: {}; nothing was changed\n", problem.what());
      return 2;
    }
    for (int k = 0; k < samples; ++k) {
      if (options.stop_at_step >= 0 && options.stop_at_step < directory.checkpoint_step(k)) {
        fmt::print(stderr,
                   "granrheo: error: --stop-at-step: step {} lies before the checkpoint of {} "
                   "(step {}); nothing was changed\n",
                   options.stop_at_step, directory.sample_dir(k).string(),
                   directory.checkpoint_step(k));
        return 2;
      }
    }
  }
  // A resumed run needs the packing file only when it starts again from step 0.
  if (!config.system.packing.empty() && !directory.any_resumed() &&
      std::holds_alternative<std::monostate>(given.grains)) {
    try {
      load_given_packing<D>(config, given);
    } catch (const io::PackingError& problem) {
      fmt::print(stderr, "granrheo: error: {}; nothing was changed\n", problem.what());
      return 2;
    }
  }
  const std::string origin = config.system.packing.empty()
                                 ? fmt::format("seed {}", config.system.seed)
                                 : fmt::format("packing {}", config.system.packing);
  say(fmt::format("granrheo: {} sample{} of {} grains in {}D at phi = {} ({}), {} = {} steps -> {}",
                  samples, samples > 1 ? "s" : "", config.system.n, D, config.system.phi, origin,
                  describe_protocol(config), steps, dir.string()));
  if (options.resume_dir) {
    say(directory.any_resumed()
            ? fmt::format("granrheo: resuming from step {}{}",
                          std::max<Step>(0, directory.checkpoint_step(0)),
                          samples > 1 ? " (sample 0)" : "")
            : fmt::format("granrheo: no checkpoint in {}: starting from step 0", dir.string()));
  }
  directory.open_outputs(run);

  ProgressLine progress_line(chatty);
  protocol::SampleHooks<D> hooks;
  hooks.stop = &stop_signal();
  hooks.resume = [&](int k) { return directory.take_resume_point<D>(k); };
  bool sheared_given = false;  // this invocation starts from the file, not from a checkpoint
  hooks.packing = [&](int) -> std::optional<protocol::Packing<D>> {
    auto* loaded = std::get_if<io::LoadedPacking<D>>(&given.grains);
    if (loaded == nullptr) return std::nullopt;
    sheared_given = true;
    return std::move(loaded->packing);
  };
  hooks.prepared = [&](int k, const protocol::SampleResult& sample) {
    protocol::SampleResult prepared = sample;
    if (sheared_given) prepared.preparation_s += given.read_s;
    directory.record_preparation(k, prepared);
    if (k == 0 && prepared.rows.empty() && directory.checkpoint_step(0) < 0) {
      const std::string fire =
          fmt::format("FIRE {} after {} iterations, residual force {:.2e}",
                      prepared.relaxation.converged ? "converged" : "stopped",
                      prepared.relaxation.iterations, prepared.relaxation.max_force);
      if (config.system.packing.empty()) {
        say(fmt::format("granrheo: {}, {:.1f} s", fire, prepared.preparation_s));
      } else {
        say(fmt::format("granrheo: read {} in {:.1f} s ({})", config.system.packing,
                        prepared.preparation_s,
                        prepared.has_relaxation ? "prepared with " + fire
                                                : "a LAMMPS data file: no FIRE result"));
      }
    }
  };
  hooks.duties = [&](int k) {
    return sample_duties<D>(k, directory, run, options, progress_line, true);
  };
  const auto wall_start = std::chrono::steady_clock::now();
  const std::vector<protocol::SampleResult> results =
      protocol::run_ensemble<D>(spec, run, samples, hooks);
  progress_line.finish();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  directory.sync();

  int failed = 0;
  for (int k = 0; k < samples; ++k) {
    const protocol::SampleResult& result = results[static_cast<std::size_t>(k)];
    if (result.error.empty()) continue;
    ++failed;
    const Step valid = directory.checkpoint_step(k);
    fmt::print(stderr, "granrheo: error: sample with seed {}: {}{}\n", result.seed, result.error,
               valid >= 0 ? fmt::format("; the checkpoint at step {} in {} is valid: once the "
                                        "cause is fixed, continue with granrheo run --resume {}",
                                        valid, directory.sample_dir(k).string(), dir.string())
                          : std::string());
  }
  const bool interrupted = std::any_of(results.begin(), results.end(), [](const auto& result) {
    return result.error.empty() && result.stats.interrupted;
  });
  if (interrupted) {
    const int signal = stop_signal().load();
    const bool in_preparation =
        std::all_of(results.begin(), results.end(), [](const auto& r) { return !r.started; });
    std::string where;
    for (int k = 0; k < samples; ++k) {
      if (!where.empty()) where += ", ";
      where += directory.checkpoint_step(k) >= 0 ? fmt::format("{}", directory.checkpoint_step(k))
                                                 : std::string("not started");
    }
    const std::string by =
        signal != 0 ? std::string(signal_name(signal))
                    : fmt::format("the step budget (--stop-at-step {})", options.stop_at_step);
    if (in_preparation) {
      fmt::print(stderr,
                 "granrheo: stopped by {} while preparing the packing (nothing sheared yet); "
                 "continue with: granrheo run --resume {} (the packing is prepared again, to the "
                 "same bits)\n",
                 by, dir.string());
    } else {
      fmt::print(stderr,
                 "granrheo: stopped by {} at step {} of {}; checkpoint written to {}; continue "
                 "with: granrheo run --resume {}\n",
                 by, where, steps,
                 samples == 1 ? directory.checkpoint_path(0) : (dir / "sample-*").string(),
                 dir.string());
    }
    return failed > 0 ? 1 : (signal != 0 ? stop_exit_code(signal) : kBudgetExitCode);
  }

  io::RunSummary summary;
  summary.config = config;
  summary.dimension = D;
  summary.box_length = protocol::packing_box_side(spec, D);
  summary.threads = omp_get_max_threads();
  summary.wall_time_total_s = wall_s;
  summary.resumed_from_step = results.front().stats.first_step;
  summary.status = failed == 0 ? "completed" : "failed";
  std::vector<const std::vector<protocol::OutputRow>*> completed;
  std::vector<io::LabelledRows> labelled;
  for (int k = 0; k < samples; ++k) {
    const protocol::SampleResult& result = results[static_cast<std::size_t>(k)];
    io::SampleSummary sample;
    sample.seed = result.seed;
    sample.status = result.error.empty() ? "completed" : "failed";
    sample.error = result.error;
    sample.preparation = result.relaxation;
    sample.preparation_s = result.preparation_s + (sheared_given ? given.read_s : 0.0);
    sample.packing = config.system.packing;
    sample.has_relaxation = result.has_relaxation;
    sample.steps = result.stats.steps;
    sample.wall_time_s = result.stats.wall_time_s;
    sample.neighbor_builds = result.stats.neighbor_builds;
    sample.last_cycle_range =
        io::last_cycle_range(run.strain, io::to_series(result.rows, run.strain));
    sample.stability = result.stats.stability;
    sample.stability_step = result.stats.first_step;
    sample.stability_worst = result.stats.stability_worst;
    sample.stability_worst_step = result.stats.stability_worst_step;
    sample.stability_checks = result.stats.stability_checks;
    sample.stability_time_s = result.stats.stability_time_s;
    sample.stability_time_s = result.stats.stability_time_s;
    summary.samples.push_back(sample);
    summary.wall_time_s = std::max(summary.wall_time_s, result.stats.wall_time_s);
    if (result.error.empty()) {
      completed.push_back(&result.rows);
      if (samples > 1) labelled.push_back({fmt::format("sample-{}", k), &result.rows});
    }
  }
  // Throughput of the time stepping (preparation excluded), all samples together.
  const double particle_steps = static_cast<double>(steps) * static_cast<double>(config.system.n) *
                                static_cast<double>(samples - failed);
  summary.steps = steps;
  summary.steps_per_s = summary.wall_time_s > 0 ? steps / summary.wall_time_s : 0.0;
  summary.particle_steps_per_s =
      summary.wall_time_s > 0 ? particle_steps / summary.wall_time_s : 0.0;
  summary.neighbor_builds = results.front().stats.neighbor_builds;

  const std::vector<protocol::OutputRow> mean = io::mean_rows(completed);
  if (samples > 1 && !mean.empty()) directory.write_mean_timeseries(mean);
  summary.last_cycle_range = io::last_cycle_range(run.strain, io::to_series(mean, run.strain));
  if (!mean.empty()) {
    labelled.push_back({"ensemble", &mean});
    summary.analysis = io::write_rheology(
        dir, run.strain, static_cast<int>(config.analysis.phase_bins), labelled, completed);
  }
  io::write_json((dir / "summary.json").string(), summary.to_json());
  if (failed == 0) {
    say(
        fmt::format("granrheo: {} steps in {:.1f} s ({:.0f} steps/s, {:.2e} particle-steps/s); "
                    "S in {} [{:.4g}, {:.4g}]",
                    steps, summary.wall_time_s, summary.steps_per_s, summary.particle_steps_per_s,
                    run.strain.periodic() ? "last cycle" : "measured rows",
                    summary.last_cycle_range.first, summary.last_cycle_range.second));
    const nlohmann::json& analysis = summary.analysis;
    if (analysis.contains("ensemble") && analysis["ensemble"].value("cycles", 0) > 0) {
      const auto& ensemble = analysis["ensemble"];
      say(
          fmt::format("granrheo: over {} measured cycle(s): G' = {:.4g}, G'' = {:.4g}, "
                      "Kelvin-Voigt G = {:.4g}, eta = {:.4g} (R^2 = {:.3f})",
                      ensemble["cycles"].get<int>(), ensemble["G_storage"].get<double>(),
                      ensemble["G_loss"].get<double>(), ensemble["kv_G"].get<double>(),
                      ensemble["kv_eta"].get<double>(), ensemble["kv_r2"].get<double>()));
    }
    for (const char* key : {"flow", "rest"}) {
      if (!analysis.contains(key)) continue;
      const auto& flow = analysis[key];
      say(fmt::format("granrheo: {}: S = {:.5g} +- {:.2g}, P = {:.5g} +- {:.2g}, Z = {:.4g}", key,
                      flow["S_mean"].get<double>(), flow["S_stderr"].get<double>(),
                      flow["P_mean"].get<double>(), flow["P_stderr"].get<double>(),
                      flow["Z_mean"].get<double>()));
    }
    say(fmt::format("granrheo: wrote {}", (dir / "timeseries.csv").string()));
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace

int run_command(const RunOptions& options) {
  // Before anything is written: a signal that arrives once config.toml exists finds the
  // handlers in place (and stops the preparation or the run with a resumable state).
  install_stop_handlers();
  io::Config config;
  std::unique_ptr<io::RunDirectory> directory;
  GivenPacking given;
  try {
    config = resolve_config(options);
    check_system_size(config);
    // A resume reads the file only if it has no checkpoint to start from (run_dimension).
    if (!options.resume_dir && !config.system.packing.empty()) {
      if (config.system.dimension == 2) {
        load_given_packing<2>(config, given);
      } else {
        load_given_packing<3>(config, given);
      }
    }
    set_threads(config, options.threads);
    if (config.output.every == 0) {
      config.output.every = protocol::auto_output_every(shear_run(config));
    }
    const protocol::ShearRun run = shear_run(config);
    const int concurrent = static_cast<int>(
        std::min<std::int64_t>(config.ensemble.samples, std::max(1, omp_get_max_threads())));
    check_memory(config, estimated_memory_bytes(config, run, concurrent));
    if (options.stop_at_step < -1) {
      throw io::ConfigError(
          fmt::format("--stop-at-step: expected a step >= 0, got {}", options.stop_at_step));
    }
    // Locks the directory for the run's whole life; a new run then claims it (--overwrite
    // removes the old run's files only once the new one is known to fit on the disk).
    directory = std::make_unique<io::RunDirectory>(config);
    check_output_space(config.output.dir, estimated_output_bytes(config, run));
    if (!options.resume_dir) {
      directory->claim(options.overwrite);
      directory->write_config();
    }
  } catch (const io::ConfigError& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  } catch (const io::PackingError& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  } catch (const io::OutputError& error) {
    fmt::print(stderr, "granrheo: error: output.dir: {}\n", error.what());
    return 2;
  }
  try {
    return config.system.dimension == 2 ? run_dimension<2>(config, options, *directory, given)
                                        : run_dimension<3>(config, options, *directory, given);
  } catch (const std::exception& failure) {
    fmt::print(stderr, "granrheo: error: {}\n", failure.what());
    return 1;
  }
}

}  // namespace granrheo::cli
