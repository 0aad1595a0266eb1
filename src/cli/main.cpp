// The granrheo command line: thin wiring of the subcommands.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>

#include "cli/compress_command.hpp"
#include "cli/export_command.hpp"
#include "cli/fit_command.hpp"
#include "cli/model_command.hpp"
#include "cli/plot_command.hpp"
#include "cli/prepare_command.hpp"
#include "cli/run_command.hpp"
#include "cli/sweep_command.hpp"
#include "io/config.hpp"

namespace {

// The error line stays one line whatever the exception's text holds.
std::string one_line(std::string text) {
  std::replace_if(
      text.begin(), text.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"granrheo: a virtual rheometer for jammed granular matter"};
  app.set_version_flag("--version", std::string("granrheo ") + GRANRHEO_VERSION);
  app.require_subcommand(1);
  // One line per error, like the config errors (the full usage is one --help away).
  app.failure_message([](const CLI::App*, const CLI::Error& error) {
    return std::string("granrheo: error: ") + error.what() + " (see --help)\n";
  });

  granrheo::cli::RunOptions run;
  CLI::App* run_app =
      app.add_subcommand("run", "Prepare a jammed packing and shear it under shear.protocol");
  run_app->add_option("config", run.config_path,
                      "TOML config; without it, the built-in default (the paper's system at "
                      "gamma0 = 1, omega = 1e-2, 2 cycles)");
  run_app->add_option("--set", run.overrides, "Override a key: section.key=value (repeatable)")
      ->allow_extra_args(false);
  run_app->add_option("--out", run.output_dir, "Output directory (output.dir)");
  run_app
      ->add_option("--threads", run.threads,
                   "OpenMP threads (output is identical for any); default: OMP_NUM_THREADS, "
                   "else every core, or one for a single sample under 3000 grains")
      ->check(CLI::Range(1, 4096));
  run_app->add_flag("--quiet", run.quiet, "No progress or messages on stderr");
  run_app->add_option("--resume", run.resume_dir,
                      "Continue the run in DIR from its checkpoint, with DIR/config.toml");
  run_app->add_flag("--overwrite", run.overwrite, "Replace another run's output in the directory");
  run_app->add_option("--stop-at-step", run.stop_at_step,
                      "Stop at this step with a checkpoint, exit code 3 (a step budget)");

  granrheo::cli::ModelOptions model;
  CLI::App* model_app = app.add_subcommand(
      "model", "Drive a constitutive model with the DEM's strain protocol; writes a run directory");
  model_app->add_option("--model", model.model,
                        "kelvin-voigt, bingham or otsuki-hayakawa (default: the config's "
                        "[model] table)");
  model_app->add_option("config", model.config_path,
                        "TOML config (a run's config.toml works); without it, the built-in "
                        "default protocol");
  model_app
      ->add_option("--set", model.overrides,
                   "Override a key: section.key=value, model.<parameter>=value (repeatable)")
      ->allow_extra_args(false);
  model_app->add_option("--out", model.output_dir, "Output directory (default runs/model-<name>)");
  model_app->add_flag("--quiet", model.quiet, "No messages on stderr");

  granrheo::cli::FitOptions fit;
  CLI::App* fit_app = app.add_subcommand(
      "fit",
      "Fit a constitutive model jointly to run directories (transient rows left out), or the "
      "Herschel-Bulkley law to the flow curve of steady runs");
  fit_app->add_option("RUN_DIR", fit.run_dirs, "Run directories")->required();
  fit_app
      ->add_option("--model", fit.model,
                   "kelvin-voigt, bingham, otsuki-hayakawa, or herschel-bulkley (S = S_c + A "
                   "rate^n over steady runs, one point per run from summary.json)")
      ->required();
  fit_app->add_option("--out", fit.output, "JSON file (default RUN_DIR/fit-<model>.json)");
  // Bound to a plain double: whether it was given (count()) decides what an absent one means,
  // which differs between the models.
  double exponent = granrheo::cli::kOtsukiHayakawaExponent;
  CLI::Option* exponent_option = fit_app->add_option(
      "--exponent", exponent,
      "Rate exponent held fixed: otsuki-hayakawa's p (default 0.4), herschel-bulkley's n "
      "(default: fitted; the paper's law is 0.4)");
  fit_app->add_flag("--offset", fit.offset,
                    "Also fit a constant stress S0 (a packing's residual shear stress)");
  fit_app->add_flag("--quiet", fit.quiet, "No table on stdout, no messages on stderr");

  granrheo::cli::PlotOptions plot;
  CLI::App* plot_app = app.add_subcommand(
      "plot",
      "Figure of run directories of one protocol: Lissajous curve (oscillatory), flow curve "
      "(steady), G' and G'' (sweeps) or G(t) (relaxation)");
  plot_app->add_option("RUN_DIR", plot.run_dirs, "Run directories")->required();
  plot_app->add_option("--out", plot.output,
                       "PNG file; the PDF and the legend's text (.legend.txt) go next to it "
                       "(default RUN_DIR/lissajous.png, flow_curve.png, moduli.png or "
                       "relaxation.png)");
  plot_app->add_option("--title", plot.title, "Figure title");
  plot_app->add_flag("--all", plot.all, "Keep the transient rows (oscillatory runs)");

  granrheo::cli::ExportOptions export_lammps;
  CLI::App* export_app = app.add_subcommand(
      "export-lammps",
      "Prepare the packing `granrheo run` would shear and write it as a LAMMPS data file");
  export_app->add_option("config", export_lammps.config_path,
                         "TOML config; without it, the built-in default");
  export_app
      ->add_option("--set", export_lammps.overrides,
                   "Override a key: section.key=value (repeatable)")
      ->allow_extra_args(false);
  export_app->add_option("--out", export_lammps.output, "Data file (default packing.data)");
  export_app->add_option("--sample", export_lammps.sample,
                         "Ensemble sample K: the packing of seed system.seed + K (default 0)");
  export_app->add_option("--threads", export_lammps.threads, "OpenMP threads")
      ->check(CLI::Range(1, 4096));
  export_app->add_flag("--quiet", export_lammps.quiet, "No message on stderr");

  granrheo::cli::SweepOptions sweep;
  CLI::App* sweep_app = app.add_subcommand(
      "sweep",
      "Run the points of a sweep file (config keys over lists or ranges, times samples), each an "
      "ordinary run directory, on local processes, MPI ranks, or one --point at a time");
  sweep_app->add_option("SWEEP", sweep.sweep_path, "Sweep file (TOML; docs/sweeps.md)")->required();
  sweep_app->add_option("--out", sweep.output_dir,
                        "Sweep directory (default runs/<the sweep file's name>)");
  sweep_app
      ->add_option("--jobs", sweep.jobs,
                   "Points at once (default: the cores divided by --threads); under mpirun, per "
                   "rank (default 1)")
      ->check(CLI::Range(1, 4096));
  sweep_app->add_option("--threads", sweep.threads, "OpenMP threads of each point (default 1)")
      ->check(CLI::Range(1, 4096));
  sweep_app->add_flag("--list", sweep.list, "Print the points (points.csv) and run nothing");
  sweep_app->add_option("--point", sweep.point,
                        "Run point I alone in this process (for job arrays and workflow engines)");
  sweep_app->add_flag("--dry-run", sweep.dry_run,
                      "Print each point's status and length; write nothing");
  sweep_app->add_option("--packings", sweep.packings_dir,
                        "Where the prepared packings are kept and shared (default DIR/packings); "
                        "sweeps of the same systems can share one");
  sweep_app->add_flag("--quiet", sweep.quiet, "No progress or messages on stderr");

  granrheo::cli::CollectOptions collect;
  CLI::App* collect_app = app.add_subcommand(
      "collect",
      "Write a sweep's tables: DIR/sweep.csv (one row per point) and DIR/summary.csv "
      "(mean and standard error over the samples)");
  collect_app->add_option("DIR", collect.dir, "Sweep directory")->required();
  collect_app->add_flag("--quiet", collect.quiet, "No message on stderr");

  granrheo::cli::PrepareOptions prepare;
  CLI::App* prepare_app = app.add_subcommand(
      "prepare",
      "Prepare the packing `granrheo run` would shear and write it for system.packing = FILE");
  prepare_app->add_option("config", prepare.config_path,
                          "TOML config; without it, the built-in default");
  prepare_app
      ->add_option("--set", prepare.overrides, "Override a key: section.key=value (repeatable)")
      ->allow_extra_args(false);
  prepare_app->add_option("--out", prepare.output, "Packing file")->required();
  prepare_app->add_option("--sample", prepare.sample,
                          "Ensemble sample K: the packing of seed system.seed + K (default 0)");
  prepare_app->add_option("--threads", prepare.threads, "OpenMP threads")
      ->check(CLI::Range(1, 4096));
  prepare_app->add_flag("--quiet", prepare.quiet, "No message on stderr");

  granrheo::cli::CompressOptions compress;
  CLI::App* compress_app = app.add_subcommand(
      "compress",
      "Jam a packing by compression with the contact law, friction included, up to a small "
      "pressure (docs/friction.md): DIR/compression.csv and DIR/summary.json");
  compress_app->add_option("config", compress.config_path,
                           "TOML config; without it, the built-in default");
  compress_app
      ->add_option("--set", compress.overrides, "Override a key: section.key=value (repeatable)")
      ->allow_extra_args(false);
  compress_app->add_option("--out", compress.output, "Run directory")->required();
  compress_app->add_option("--start-phi", compress.start_phi,
                           "Packing fraction of the grains FIRE places at rest (default 0.5)");
  compress_app->add_option("--rate", compress.compression.rate,
                           "Compression rate d phi / dt (default 1e-4)");
  compress_app->add_option("--drag", compress.compression.drag,
                           "Background drag rate on velocities and spins (default 0.1)");
  compress_app->add_option("--pressure", compress.compression.target_pressure,
                           "Target pressure at which the packing is jammed (default 1e-4)");
  compress_app->add_option("--kinetic-tolerance", compress.compression.kinetic_tolerance,
                           "Relaxed when E_kin per grain is below this (default 1e-14)");
  compress_app->add_option("--observe-every", compress.compression.observe_every,
                           "Steps between rows and decisions (default 50)");
  compress_app->add_option("--max-phi", compress.compression.max_phi,
                           "Give up beyond this packing fraction (default 0.95)");
  compress_app->add_option("--max-steps", compress.compression.max_steps,
                           "Give up after this many steps (default 5e7)");
  compress_app->add_option("--threads", compress.threads, "OpenMP threads")
      ->check(CLI::Range(1, 4096));
  compress_app->add_flag("--overwrite", compress.overwrite, "Replace an earlier compression");
  compress_app->add_flag("--quiet", compress.quiet, "No message on stderr");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);
    // Usage errors are bad input: exit code 2, like a bad config.
    return code == 0 ? 0 : 2;
  }
  // The subcommands answer bad input themselves (one line, exit code 2). Whatever still escapes
  // them gets the same one line instead of std::terminate's abort: a ConfigError is bad input
  // (2), anything else a failure of the run (1).
  try {
    if (run_app->parsed()) return granrheo::cli::run_command(run);
    if (model_app->parsed()) return granrheo::cli::model_command(model);
    if (fit_app->parsed()) {
      if (exponent_option->count() > 0) fit.exponent = exponent;
      return granrheo::cli::fit_command(fit);
    }
    if (plot_app->parsed()) return granrheo::cli::plot_command(plot);
    if (sweep_app->parsed()) return granrheo::cli::sweep_command(sweep);
    if (collect_app->parsed()) return granrheo::cli::collect_command(collect);
    if (export_app->parsed()) return granrheo::cli::export_lammps_command(export_lammps);
    if (prepare_app->parsed()) return granrheo::cli::prepare_command(prepare);
    if (compress_app->parsed()) return granrheo::cli::compress_command(compress);
  } catch (const granrheo::io::ConfigError& error) {
    std::fprintf(stderr, "granrheo: error: %s\n", one_line(error.what()).c_str());
    return 2;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "granrheo: error: %s\n", one_line(error.what()).c_str());
    return 1;
  }
  return 0;
}
