// Run configuration: the TOML file, the built-in defaults and their validation.
//
// Every key a user can set lives in `Config`; `parse_config` reads TOML text (the file plus any
// `--set section.key=value` overrides) and rejects unknown keys, wrong types and out-of-range
// values with a `ConfigError` whose message is one line naming the key. `to_toml` writes the
// fully resolved config so that running it again reproduces the run bit for bit.
//
// The contract, fuzzed by fuzz/fuzz_config.cpp: for any input text and overrides these functions
// either return a config that `validate` accepts and that `to_toml` writes back to the same
// config, or throw a ConfigError with a one-line message; never another exception, short of
// running out of memory.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "contact/laws.hpp"
#include "core/strain_protocol.hpp"

namespace granrheo::io {

// One grain species: diameter (units of sigma_0) and how many grains of it.
struct Species {
  double diameter = 1.0;
  std::int64_t count = 0;
};

struct SystemConfig {
  int dimension = 3;
  std::int64_t n = 4000;
  double phi = 0.67;
  // The paper's mixture: 0.7, 0.8, 0.9, 1.0 in equal numbers (n / 4 each). When `species` is
  // empty, `diameters` are split evenly over `n`; otherwise `species` gives explicit counts and
  // `n` must equal their sum.
  std::vector<double> diameters = {0.7, 0.8, 0.9, 1.0};
  std::vector<Species> species;
  std::uint64_t seed = 1;
  // A prepared packing to shear instead of preparing one with FIRE (io/packing_file.hpp): a
  // file of `granrheo prepare` or a LAMMPS data file, relative to the current directory; its
  // grains must match dimension, n, the species and phi. "" prepares with FIRE from `seed`.
  std::string packing;
};

struct ContactConfig {
  // The contact law (contact/laws.hpp, docs/physics.md, docs/friction.md): "linear", the
  // paper's spring and dashpot; "hertz", F = sqrt(R* delta) (k delta - eta v_n); and the two
  // with Cundall-Strack friction, "linear-friction" and "hertz-mindlin".
  std::string law = "linear";
  double k = 1.0;    // normal spring constant, paper eq. (1)
  double eta = 1.0;  // normal viscous constant, paper eq. (2)
  // The tangential spring, dashpot and friction coefficient of the frictional laws
  // (contact/tangential.hpp); read by those laws only. The defaults are LAMMPS's customary
  // kt = 2/7 k and gamma_t = gamma_n / 2 at k = eta = 1, with mu = 0.5.
  double kt = 2.0 / 7.0;
  double eta_t = 0.5;
  double mu = 0.5;
};

// The law's constants (contact::make_law) from the config's.
inline contact::LawParameters contact_law_parameters(const ContactConfig& contact) {
  return {contact.k, contact.eta, contact.kt, contact.eta_t, contact.mu};
}

struct IntegratorConfig {
  double dt = 0.2;  // paper: leapfrog with Delta t = 0.2
  // Fixed-point corrections of the full-step velocity fed to the dashpot (integrate/
  // sllod_leapfrog.hpp): 0 = predictor only, 1 = restitution within 6% of exp(-pi) at dt = 0.2.
  // Unset: the law's default, velocity_corrections(config).
  std::optional<std::int64_t> velocity_corrections;
};

struct NeighborConfig {
  double skin = 0.3;  // Verlet skin beyond the largest contact distance
};

struct PreparationConfig {
  double force_tolerance = 1e-10;  // FIRE stops when every grain's net force is below this
  std::int64_t max_iterations = 2000000;
};

// The strain protocol (core/strain_protocol.hpp) and its keys; each protocol reads only its own
// (docs/protocols.md):
//   oscillatory      gamma0, omega, cycles, transient_cycles (gamma0 = 0: at rest)
//   steady           rate, strain, transient_strain
//   relaxation       gamma0, ramp_time, duration
//   amplitude-sweep  gamma0_min, gamma0_max, points, omega, cycles, transient_cycles
//   frequency-sweep  omega_max, omega_min, points, gamma0, cycles, transient_cycles
struct ShearConfig {
  std::string protocol = "oscillatory";
  double gamma0 = 1.0;
  double omega = 1e-2;
  double cycles = 2.0;
  double transient_cycles = 1.0;
  double rate = 1e-3;
  double strain = 5.0;
  double transient_strain = 1.0;
  double ramp_time = 10.0;
  double duration = 1000.0;
  double gamma0_min = 1e-3;
  double gamma0_max = 1.0;
  double omega_min = 1e-3;
  double omega_max = 1e-1;
  std::int64_t points = 7;
};

// The protocols shear.protocol accepts, in the order the docs list them.
inline constexpr const char* kProtocolNames[] = {"oscillatory", "steady", "relaxation",
                                                 "amplitude-sweep", "frequency-sweep"};

struct OutputConfig {
  std::string dir = "runs/default";
  // Rows of timeseries.csv are written every `every` steps; 0 means "about 1000 rows per cycle",
  // resolved to a number before the run starts and written so in config.toml.
  std::int64_t every = 0;
  // A frame of trajectory.xyz (extended XYZ, io/trajectory.hpp) every `trajectory_every` steps,
  // from step 0; 0 writes no trajectory.
  std::int64_t trajectory_every = 0;
  // A checkpoint (DIR/checkpoint.bin) every `checkpoint_every` steps (0: none by step count)
  // and whenever `checkpoint_interval_s` seconds of wall-clock time have passed since the last
  // one (0: none by time); a run also checkpoints at its end and when stopped by SIGINT or
  // SIGTERM. Neither decides the physics or the outputs: a run may be resumed with other values.
  std::int64_t checkpoint_every = 0;
  double checkpoint_interval_s = 600.0;
};

struct EnsembleConfig {
  // Independent packings (seeds seed, seed + 1, ...) sheared alike, run side by side.
  std::int64_t samples = 1;
};

struct AnalysisConfig {
  std::int64_t phase_bins = 64;  // bins of the phase-averaged Lissajous curve
};

struct Config {
  SystemConfig system;
  ContactConfig contact;
  IntegratorConfig integrator;
  NeighborConfig neighbor;
  PreparationConfig preparation;
  ShearConfig shear;
  OutputConfig output;
  EnsembleConfig ensemble;
  AnalysisConfig analysis;
};

// A bad input. `what()` is one line that names the key or file and what was expected.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The corrections a run makes: integrator.velocity_corrections if set, else the law's default,
// 1 for the frictionless laws and 2 for the frictional ones (with one, the tangential modes of a
// frictional packing are amplified at the paper's dt and its contacts slide where they should
// stick: docs/friction.md).
std::int64_t velocity_corrections(const Config& config);

// Parses TOML text over the defaults and validates the result. `source_name` names the file in
// messages.
Config parse_config(const std::string& toml_text, const std::string& source_name);

// Reads and parses a file; a missing file or a directory is a ConfigError naming the path.
Config load_config_file(const std::string& path);

// Applies one `section.key=value` override (value in TOML syntax; bare words are strings).
void apply_override(Config& config, const std::string& assignment);

// Checks ranges and consistency of the whole config; throws ConfigError.
void validate(const Config& config);

// The resolved config as TOML text, every key written.
std::string to_toml(const Config& config);

// The strain protocol of a validated config: the one builder that the run, the models, the
// readers and the analysis share.
StrainProtocol strain_protocol(const ShearConfig& shear);

// The points of a sweep: `points` values from `first` to `last`, evenly spaced in log (first
// and last exactly).
std::vector<double> log_spaced(double first, double last, std::int64_t points);

// TOML literals as to_toml writes them: a double that reads back to the same bits (integral
// values keep a ".0"), and a basic string with its escapes.
std::string toml_literal(double value);
std::string toml_literal(std::string_view text);

// Per-species grain counts as they will be created: explicit species, or `diameters` split
// evenly over `n` (the remainder going to the first species).
std::vector<Species> resolved_species(const SystemConfig& system);

}  // namespace granrheo::io
