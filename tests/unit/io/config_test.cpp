// Tests for the run configuration: defaults, rejected inputs, overrides and the TOML round trip.

#include "io/config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace granrheo::io {
namespace {

// Runs `f`, expecting a ConfigError, and returns its message.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no ConfigError thrown";
  return {};
}

bool same(const Config& a, const Config& b) {
  const auto same_species = [](const std::vector<Species>& x, const std::vector<Species>& y) {
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (x[i].diameter != y[i].diameter || x[i].count != y[i].count) return false;
    }
    return true;
  };
  return a.system.dimension == b.system.dimension && a.system.n == b.system.n &&
         a.system.phi == b.system.phi && a.system.diameters == b.system.diameters &&
         same_species(a.system.species, b.system.species) && a.system.seed == b.system.seed &&
         a.system.packing == b.system.packing && a.contact.law == b.contact.law &&
         a.contact.k == b.contact.k && a.contact.eta == b.contact.eta &&
         a.integrator.dt == b.integrator.dt && a.neighbor.skin == b.neighbor.skin &&
         a.preparation.force_tolerance == b.preparation.force_tolerance &&
         a.preparation.max_iterations == b.preparation.max_iterations &&
         a.shear.protocol == b.shear.protocol && a.shear.gamma0 == b.shear.gamma0 &&
         a.shear.omega == b.shear.omega && a.shear.cycles == b.shear.cycles &&
         a.shear.transient_cycles == b.shear.transient_cycles && a.output.dir == b.output.dir &&
         a.output.every == b.output.every;
}

TEST(Config, DefaultsAreValid) {
  EXPECT_NO_THROW(validate(Config{}));
  EXPECT_TRUE(same(parse_config("", "empty.toml"), Config{}));
}

TEST(Config, ReadsEveryKey) {
  const Config c = parse_config(R"(
[system]
dimension = 2
n = 10
phi = 0.8
diameters = [1.0, 1.4]
species = [{diameter = 1.0, count = 6}, {diameter = 1.4, count = 4}]
seed = 42
[contact]
k = 2.0
eta = 0.5
[integrator]
dt = 0.1
[neighbor]
skin = 0.25
[preparation]
force_tolerance = 1e-12
max_iterations = 1000
[shear]
protocol = "oscillatory"
gamma0 = 1
omega = 0.001
cycles = 5
transient_cycles = 2.5
[output]
dir = "runs/a"
every = 7
)",
                                "c.toml");
  EXPECT_EQ(c.system.dimension, 2);
  EXPECT_EQ(c.system.n, 10);
  EXPECT_EQ(c.system.phi, 0.8);
  EXPECT_EQ(c.system.diameters, (std::vector<double>{1.0, 1.4}));
  ASSERT_EQ(c.system.species.size(), 2u);
  EXPECT_EQ(c.system.species[1].diameter, 1.4);
  EXPECT_EQ(c.system.species[1].count, 4);
  EXPECT_EQ(c.system.seed, 42u);
  EXPECT_EQ(c.contact.k, 2.0);
  EXPECT_EQ(c.contact.eta, 0.5);
  EXPECT_EQ(c.integrator.dt, 0.1);
  EXPECT_EQ(c.neighbor.skin, 0.25);
  EXPECT_EQ(c.preparation.force_tolerance, 1e-12);
  EXPECT_EQ(c.preparation.max_iterations, 1000);
  EXPECT_EQ(c.shear.gamma0, 1.0);  // an integer where a float is expected
  EXPECT_EQ(c.shear.omega, 0.001);
  EXPECT_EQ(c.shear.cycles, 5.0);
  EXPECT_EQ(c.shear.transient_cycles, 2.5);
  EXPECT_EQ(c.output.dir, "runs/a");
  EXPECT_EQ(c.output.every, 7);
}

TEST(Config, ArrayOfTablesSpeciesSyntax) {
  const Config c = parse_config(R"(
[system]
n = 3
[[system.species]]
diameter = 1.0
count = 1
[[system.species]]
diameter = 1.2
count = 2
)",
                                "c.toml");
  ASSERT_EQ(c.system.species.size(), 2u);
  EXPECT_EQ(c.system.species[1].count, 2);
}

TEST(Config, TypeErrorMessageFormat) {
  EXPECT_EQ(error_of([] { parse_config("[system]\nn = \"4000\"\n", "config.toml"); }),
            "config.toml: system.n: expected an integer, got string");
}

// --- Rejected inputs ----------------------------------------------------------------------------

struct BadCase {
  const char* name;  // test name suffix
  const char* toml;
  const char* key;       // must appear in the message
  const char* contains;  // and so must this, if not empty
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadInput : public testing::TestWithParam<BadCase> {};

TEST_P(BadInput, ThrowsOneLineNamingTheKey) {
  const BadCase& c = GetParam();
  const std::string message = error_of([&] { parse_config(c.toml, "config.toml"); });
  EXPECT_NE(message.find(c.key), std::string::npos) << message;
  EXPECT_NE(message.find(c.contains), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(message.rfind("config.toml", 0), 0u) << message;
}

const BadCase kBadCases[] = {
    // Wrong types, one per key.
    {"dimension_type", "[system]\ndimension = \"3\"", "system.dimension", "expected an integer"},
    {"dimension_float", "[system]\ndimension = 3.0", "system.dimension", "got float"},
    {"dimension_huge", "[system]\ndimension = 9999999999", "system.dimension", "out of range"},
    {"n_type", "[system]\nn = \"4000\"", "system.n", "got string"},
    {"phi_type", "[system]\nphi = \"x\"", "system.phi", "expected a number"},
    {"diameters_type", "[system]\ndiameters = 1.0", "system.diameters", "got float"},
    {"diameters_element", "[system]\ndiameters = [1.0, \"a\"]", "system.diameters[1]",
     "got string"},
    {"species_type", "[system]\nspecies = 3", "system.species", "got integer"},
    {"species_element", "[system]\nspecies = [1]", "system.species[0]", "got integer"},
    {"species_count_type", "[system]\nspecies = [{diameter = 1.0, count = 1.5}]",
     "system.species[0].count", "expected an integer"},
    {"species_diameter_type", "[system]\nspecies = [{diameter = \"1\", count = 1}]",
     "system.species[0].diameter", "expected a number"},
    {"species_unknown", "[system]\nspecies = [{diameter = 1.0, cont = 2}]",
     "system.species[0].cont", "did you mean 'system.species[0].count'?"},
    {"species_missing_count", "[system]\nspecies = [{diameter = 1.0}]", "system.species[0]",
     "missing key 'count'"},
    {"seed_type", "[system]\nseed = 1.5", "system.seed", "expected an integer"},
    {"seed_negative", "[system]\nseed = -1", "system.seed", "non-negative"},
    {"k_type", "[contact]\nk = true", "contact.k", "got boolean"},
    {"eta_type", "[contact]\neta = [1]", "contact.eta", "got array"},
    {"dt_type", "[integrator]\ndt = \"0.1\"", "integrator.dt", "got string"},
    {"skin_type", "[neighbor]\nskin = {a = 1}", "neighbor.skin", "got table"},
    {"force_tolerance_type", "[preparation]\nforce_tolerance = \"1e-10\"",
     "preparation.force_tolerance", "got string"},
    {"max_iterations_type", "[preparation]\nmax_iterations = 1.5", "preparation.max_iterations",
     "got float"},
    {"protocol_type", "[shear]\nprotocol = 1", "shear.protocol", "expected a string"},
    {"gamma0_type", "[shear]\ngamma0 = \"1\"", "shear.gamma0", "got string"},
    {"omega_type", "[shear]\nomega = true", "shear.omega", "got boolean"},
    {"cycles_type", "[shear]\ncycles = \"2\"", "shear.cycles", "got string"},
    {"transient_cycles_type", "[shear]\ntransient_cycles = 1979-05-27", "shear.transient_cycles",
     "got date"},
    {"dir_type", "[output]\ndir = 5", "output.dir", "expected a string"},
    {"every_type", "[output]\nevery = 1.0", "output.every", "got float"},
    {"n_float", "[system]\nn = 4000.0", "system.n", "got float"},
    {"velocity_corrections_type", "[integrator]\nvelocity_corrections = 1.0",
     "integrator.velocity_corrections", "got float"},
    {"trajectory_every_type", "[output]\ntrajectory_every = \"5\"", "output.trajectory_every",
     "got string"},
    {"samples_type", "[ensemble]\nsamples = 2.0", "ensemble.samples", "got float"},
    {"phase_bins_type", "[analysis]\nphase_bins = \"64\"", "analysis.phase_bins", "got string"},
    {"section_array_of_tables", "[[system]]\nn = 5", "system", "expected a table, got array"},
    {"key_array_of_tables", "[[shear.gamma0]]\na = 1", "shear.gamma0", "got array"},
    {"species_empty_table", "[system]\nspecies = [{}]", "system.species[0]",
     "missing key 'diameter'"},
    {"section_type", "system = 5", "system", "expected a table"},
    // Out of range.
    {"dimension_1", "[system]\ndimension = 1", "system.dimension", "2 or 3"},
    {"dimension_4", "[system]\ndimension = 4", "system.dimension", "2 or 3"},
    {"n_1", "[system]\nn = 1", "system.n", "2 <= n"},
    {"n_negative", "[system]\nn = -4000", "system.n", "2 <= n"},
    {"n_beyond_32_bit_ids", "[system]\nn = 4294967296", "system.n", "n <= 4294967295"},
    {"phi_negative", "[system]\nphi = -0.5", "system.phi", "0 < phi < 1"},
    {"phi_above_1", "[system]\nphi = 1.2", "system.phi", "0 < phi < 1"},
    {"phi_inf", "[system]\nphi = inf", "system.phi", "got inf"},
    {"diameters_nan", "[system]\ndiameters = [1.0, nan]", "system.diameters[1]", "finite"},
    {"diameters_inf", "[system]\ndiameters = [inf]", "system.diameters[0]", "finite"},
    {"diameters_negative_zero", "[system]\ndiameters = [-0.0]", "system.diameters[0]", "> 0"},
    {"phi_0", "[system]\nphi = 0", "system.phi", "0 < phi < 1"},
    {"phi_1", "[system]\nphi = 1.0", "system.phi", "0 < phi < 1"},
    {"phi_nan", "[system]\nphi = nan", "system.phi", "got nan"},
    {"diameters_empty", "[system]\ndiameters = []", "system.diameters", "at least one"},
    {"diameters_zero", "[system]\ndiameters = [1.0, 0.0]", "system.diameters[1]", "> 0"},
    {"diameters_negative", "[system]\ndiameters = [-1]", "system.diameters[0]", "> 0"},
    {"species_count_negative",
     "[system]\nn = 2\nspecies = [{diameter = 1.0, count = 3}, {diameter = 1.0, count = -1}]",
     "system.species[1].count", ">= 0"},
    {"species_diameter_zero", "[system]\nn = 2\nspecies = [{diameter = 0.0, count = 2}]",
     "system.species[0].diameter", "> 0"},
    {"species_sum", "[system]\nn = 4000\nspecies = [{diameter = 1.0, count = 3990}]",
     "system.species", "sum to system.n = 4000, got 3990"},
    {"k_0", "[contact]\nk = 0", "contact.k", "> 0"},
    {"law_unknown", "[contact]\nlaw = \"hooke\"", "contact.law",
     "one of \"linear\", \"hertz\", \"linear-friction\", \"hertz-mindlin\", got \"hooke\""},
    {"mu_frictionless", "[contact]\nmu = 0.3", "contact.mu", "read by the frictional laws only"},
    {"kt_zero", "[contact]\nlaw = \"linear-friction\"\nkt = 0", "contact.kt", "> 0"},
    {"eta_t_negative", "[contact]\nlaw = \"hertz-mindlin\"\neta_t = -1", "contact.eta_t", ">= 0"},
    {"mu_nan", "[contact]\nlaw = \"linear-friction\"\nmu = nan", "contact.mu", "mu >= 0"},
    {"k_inf", "[contact]\nk = inf", "contact.k", "finite"},
    {"eta_negative", "[contact]\neta = -1", "contact.eta", ">= 0"},
    {"eta_nan", "[contact]\neta = nan", "contact.eta", "finite"},
    {"dt_negative", "[integrator]\ndt = -0.1", "integrator.dt", "0 < dt"},
    {"dt_nan", "[integrator]\ndt = nan", "integrator.dt", "got nan"},
    {"velocity_corrections_negative", "[integrator]\nvelocity_corrections = -1",
     "integrator.velocity_corrections", "0 <= velocity_corrections <= 8"},
    {"velocity_corrections_9", "[integrator]\nvelocity_corrections = 9",
     "integrator.velocity_corrections", "<= 8"},
    {"dt_0", "[integrator]\ndt = 0", "integrator.dt", "0 < dt"},
    {"dt_unstable", "[integrator]\ndt = 1.5", "integrator.dt", "stability"},
    {"dt_at_limit", "[integrator]\ndt = 1.4142135623730951", "integrator.dt", "stability"},
    {"dt_zero_hertz", "[contact]\nlaw = \"hertz\"\n[integrator]\ndt = 0", "integrator.dt",
     "0 < dt"},
    {"dt_unstable_stiff", "[contact]\nk = 100\n[integrator]\ndt = 0.15", "integrator.dt",
     "sqrt(2m/k) = 0.141421"},
    {"skin_0", "[neighbor]\nskin = 0", "neighbor.skin", "> 0"},
    {"force_tolerance_0", "[preparation]\nforce_tolerance = 0", "preparation.force_tolerance",
     "> 0"},
    {"max_iterations_0", "[preparation]\nmax_iterations = 0", "preparation.max_iterations", ">= 1"},
    {"protocol_unknown", "[shear]\nprotocol = \"stedy\"", "shear.protocol", "amplitude-sweep"},
    {"gamma0_negative", "[shear]\ngamma0 = -1", "shear.gamma0", ">= 0"},
    {"omega_0", "[shear]\nomega = 0", "shear.omega", "> 0"},
    {"omega_negative", "[shear]\nomega = -0.01", "shear.omega", "> 0"},
    {"omega_inf", "[shear]\nomega = inf", "shear.omega", "finite"},
    {"gamma0_inf", "[shear]\ngamma0 = inf", "shear.gamma0", "finite"},
    {"protocol_empty", "[shear]\nprotocol = \"\"", "shear.protocol", "oscillatory"},
    {"too_many_steps", "[shear]\ncycles = 1e15\ntransient_cycles = 0", "shear.cycles",
     "2^53 steps"},
    {"too_many_steps_per_cycle", "[shear]\nomega = 1e-20", "shear.omega", "2^53 steps per cycle"},
    {"steps_per_cycle_infinite", "[shear]\nomega = 5e-324", "shear.omega",
     "got inf steps per cycle"},
    // Found by the fuzz target's contract check (fuzz/fuzz_config.cpp): a tiny fraction of a
    // cycle of 3e301 steps passed as 3e11 steps in all, and auto_output_every's llround of
    // 3e298 steps per row came out as 1 (a row every step) instead of an error.
    {"fuzz_steps_per_cycle_beyond_llround",
     "[shear]\nomega = 1e-300\ncycles = 1e-290\ntransient_cycles = 0", "shear.omega",
     "2^53 steps per cycle"},
    {"cycles_0", "[shear]\ncycles = 0\ntransient_cycles = 0", "shear.cycles", "> 0"},
    {"transient_negative", "[shear]\ntransient_cycles = -1", "shear.transient_cycles", "0 <="},
    {"transient_equal", "[shear]\ncycles = 2\ntransient_cycles = 2", "shear.transient_cycles",
     "< shear.cycles = 2.0"},
    {"dir_empty", "[output]\ndir = \"\"", "output.dir", "non-empty"},
    {"every_negative", "[output]\nevery = -1", "output.every", ">= 0"},
    {"dir_with_nul", "[output]\ndir = \"runs/a\\u0000b\"", "output.dir", "without NUL"},
    {"trajectory_every_negative", "[output]\ntrajectory_every = -5", "output.trajectory_every",
     ">= 0"},
    {"samples_0", "[ensemble]\nsamples = 0", "ensemble.samples", "1 <= samples"},
    {"samples_huge", "[ensemble]\nsamples = 4097", "ensemble.samples", "<= 4096"},
    {"phase_bins_1", "[analysis]\nphase_bins = 1", "analysis.phase_bins", "2 <= phase_bins"},
    {"phase_bins_huge", "[analysis]\nphase_bins = 100001", "analysis.phase_bins", "<= 100000"},
    // Unknown keys and sections.
    {"unknown_key", "[system]\nnn = 5", "system.nn", "did you mean 'system.n'?"},
    {"unknown_key_typo", "[shear]\ngama0 = 1", "shear.gama0", "did you mean 'shear.gamma0'?"},
    {"unknown_key_wrong_section", "[system]\ndt = 0.1", "system.dt",
     "did you mean 'integrator.dt'?"},
    {"unknown_key_no_suggestion", "[system]\nbogus = 1", "system.bogus", "unknown key"},
    {"unknown_subtable", "[system.extra]\na = 1", "system.extra", "unknown key"},
    {"unknown_section", "[sytem]\nn = 5", "sytem", "did you mean 'system'?"},
    {"unknown_section_no_suggestion", "[bogus]\nn = 5", "bogus", "unknown section"},
    {"unknown_section_typo", "[integrater]\ndt = 0.1", "integrater", "did you mean 'integrator'?"},
    {"unknown_section_case", "[Shear]\nomega = 0.1", "Shear", "did you mean 'shear'?"},
    {"unknown_key_plural", "[analysis]\nphase_bin = 32", "analysis.phase_bin",
     "did you mean 'analysis.phase_bins'?"},
    {"unknown_key_singular", "[integrator]\nvelocity_correction = 1",
     "integrator.velocity_correction", "did you mean 'integrator.velocity_corrections'?"},
    {"key_outside_section", "n = 5", "'n'", "did you mean 'system.n'?"},
    {"control_char_key", "[system]\n\"a\\nb\" = 1", "system.a\\nb", "unknown key"},
    // Malformed TOML: file, line and column.
    {"malformed_header", "[system\nn = 5", "config.toml:1:", ""},
    {"malformed_value", "[system]\nn = = 5", "config.toml:2:", ""},
    {"duplicate_key", "[system]\nn = 5\nn = 6", "config.toml:3:", ""},
    {"duplicate_section", "[shear]\nomega = 0.1\n[shear]\ncycles = 3", "config.toml:3:", ""},
    {"unterminated_string", "[output]\ndir = \"runs", "config.toml:2:", ""},
    {"missing_value", "[system]\nn =", "config.toml:2:", ""},
    {"invalid_utf8", "[output]\ndir = \"\xff\"", "config.toml:2:", ""},
    {"bare_word_value", "[shear]\nprotocol = oscillatory", "config.toml:2:", ""},
};

INSTANTIATE_TEST_SUITE_P(Config, BadInput, testing::ValuesIn(kBadCases),
                         [](const testing::TestParamInfo<BadCase>& info) {
                           return std::string(info.param.name);
                         });

TEST(Config, ValidateRejectsSeedThatTomlCannotHold) {
  Config c;
  c.system.seed = std::numeric_limits<std::uint64_t>::max();
  EXPECT_NE(error_of([&] { validate(c); }).find("system.seed"), std::string::npos);
}

// The limit is sqrt(2 m / k) with the grains' one mass m = 1 (io/config.cpp derives it).
TEST(Config, DtJustBelowStabilityLimitIsAccepted) {
  Config c;
  c.integrator.dt = std::nextafter(std::sqrt(2.0), 0.0);
  EXPECT_NO_THROW(validate(c));
  c.contact.k = 100.0;
  c.integrator.dt = std::nextafter(std::sqrt(2.0 / 100.0), 0.0);
  EXPECT_NO_THROW(validate(c));
  c.integrator.dt = std::sqrt(2.0 / 100.0);
  EXPECT_NE(error_of([&] { validate(c); }).find("integrator.dt"), std::string::npos);
}

// Only the absurd is refused: soft grains pressed far past close packing, a long run, the
// largest system the 32-bit grain indices allow.
TEST(Config, ExtremeButPossibleValuesAreAccepted) {
  Config c;
  c.system.phi = 0.99;
  c.shear.omega = 1e-6;
  c.shear.cycles = 1e6;  // 3.1e13 steps at dt = 0.2
  c.shear.transient_cycles = 0.0;
  c.contact.eta = 0.0;
  c.shear.gamma0 = 0.0;
  c.system.n = 4294967295;
  EXPECT_NO_THROW(validate(c));
}

// --- Overrides ----------------------------------------------------------------------------------

TEST(Config, OverridesUseTomlSyntax) {
  Config c;
  apply_override(c, "shear.gamma0=1e-4");
  apply_override(c, "system.diameters=[1.0]");
  apply_override(c, "output.dir=runs/x");
  apply_override(c, "system.n = 500");
  apply_override(c, "shear.protocol=\"oscillatory\"");
  apply_override(c, "shear.cycles=3");
  apply_override(c, "system.species=[{diameter = 1.0, count = 500}]");
  EXPECT_EQ(c.shear.gamma0, 1e-4);
  EXPECT_EQ(c.system.diameters, std::vector<double>{1.0});
  EXPECT_EQ(c.output.dir, "runs/x");
  EXPECT_EQ(c.system.n, 500);
  EXPECT_EQ(c.shear.cycles, 3.0);
  ASSERT_EQ(c.system.species.size(), 1u);
  EXPECT_EQ(c.system.species[0].count, 500);
  EXPECT_NO_THROW(validate(c));
}

TEST(Config, OverrideValueMayContainEquals) {
  Config c;
  apply_override(c, "output.dir=runs/a=b");
  EXPECT_EQ(c.output.dir, "runs/a=b");
}

TEST(Config, OverridesDoNotValidate) {
  Config c;
  apply_override(c, "integrator.dt=5");
  EXPECT_EQ(c.integrator.dt, 5.0);
  EXPECT_NE(error_of([&] { validate(c); }).find("integrator.dt"), std::string::npos);
}

TEST(Config, BadOverrides) {
  struct Case {
    const char* assignment;
    const char* contains;
  };
  const Case cases[] = {
      {"shear.gamma0", "section.key=value"},
      {"shear.gama0=1", "did you mean 'shear.gamma0'?"},
      {"sheer.gamma0=1", "did you mean 'shear'?"},
      {"n=5", "did you mean 'system.n'?"},
      {"system.n=abc", "system.n: expected an integer, got string"},
      {"system.n=1.5", "system.n: expected an integer, got float"},
      {"system.diameters=[1.0,", "system.diameters: invalid TOML value"},
      {"output.dir=\"unterminated", "output.dir: invalid TOML value"},
      {"system.n=1\n[contact]\nk = 2", "system.n"},
      {"system.n=1\nphi = 0.5", "system.n"},
  };
  for (const Case& c : cases) {
    Config config;
    const std::string message = error_of([&] { apply_override(config, c.assignment); });
    EXPECT_NE(message.find(c.contains), std::string::npos) << c.assignment << " -> " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_TRUE(same(config, Config{})) << "a rejected override changes nothing: " << c.assignment;
  }
}

// `--set` overrides go through the same checks as a file. Each case resolves a config the way
// `granrheo run` does (cli/run_command.cpp): the file, then the overrides, then validate.
struct BadOverrideCase {
  const char* name;
  const char* assignment;
  const char* contains;
};

void PrintTo(const BadOverrideCase& c, std::ostream* os) { *os << c.name; }

class BadOverride : public testing::TestWithParam<BadOverrideCase> {};

TEST_P(BadOverride, ThrowsOneLine) {
  const BadOverrideCase& c = GetParam();
  const std::string message = error_of([&] {
    Config config = parse_config("", "config.toml");
    apply_override(config, c.assignment);
    validate(config);
  });
  EXPECT_NE(message.find(c.contains), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

const BadOverrideCase kBadOverrides[] = {
    {"no_equals", "shear.gamma0", "section.key=value"},
    {"empty", "", "section.key=value"},
    {"unknown_key", "shear.gama0=1", "unknown key 'shear.gama0', did you mean 'shear.gamma0'?"},
    {"unknown_section", "sheer.omega=1", "no section 'sheer', did you mean 'shear'?"},
    {"no_section", "omega=1", "did you mean 'shear.omega'?"},
    {"wrong_section", "system.dt=0.1", "did you mean 'integrator.dt'?"},
    {"empty_key", "=5", "unknown key ''"},
    {"n_type", "system.n=abc", "system.n: expected an integer, got string"},
    {"omega_type", "shear.omega=\"fast\"", "shear.omega: expected a number, got string"},
    {"omega_empty", "shear.omega=", "shear.omega: expected a number, got string"},
    {"diameters_type", "system.diameters=0.5", "system.diameters: expected an array of numbers"},
    {"diameters_unclosed", "system.diameters=[1.0,", "system.diameters: invalid TOML value"},
    {"phi_0", "system.phi=0", "system.phi: expected 0 < phi < 1, got 0.0"},
    {"phi_1", "system.phi=1", "system.phi: expected 0 < phi < 1, got 1.0"},
    {"n_1", "system.n=1", "system.n: expected 2 <= n"},
    {"dt_0", "integrator.dt=0", "integrator.dt: expected 0 < dt"},
    {"dt_unstable", "integrator.dt=1.5", "leapfrog stability limit"},
    {"omega_0", "shear.omega=0", "shear.omega: expected a finite omega > 0"},
    {"gamma0_negative", "shear.gamma0=-1e-3", "shear.gamma0: expected a finite gamma0 >= 0"},
    {"eta_negative", "contact.eta=-0.1", "contact.eta: expected a finite eta >= 0"},
    {"diameters_empty", "system.diameters=[]", "system.diameters: expected at least one"},
    {"diameters_negative", "system.diameters=[0.5, -1]", "system.diameters[1]"},
    {"dir_empty", "output.dir=", "output.dir: expected a non-empty path"},
    {"smuggled_section", "system.n=1\n[contact]\nk = 2", "system.n"},
};

INSTANTIATE_TEST_SUITE_P(Config, BadOverride, testing::ValuesIn(kBadOverrides),
                         [](const testing::TestParamInfo<BadOverrideCase>& info) {
                           return std::string(info.param.name);
                         });

// TOML text cannot hold a NUL byte (a C string in the table above could not either).
TEST(Config, EmbeddedNulIsMalformed) {
  const std::string text("[system]\nn = 5\0\n", 16);
  const std::string message = error_of([&] { parse_config(text, "config.toml"); });
  EXPECT_EQ(message.rfind("config.toml:2:", 0), 0u) << message;
}

// toml++ 3.3 recurses once per part of a dotted key or table header: 50000 parts crashed
// granrheo with a stack overflow (found probing the fuzz target with inputs longer than its
// -max_len). Long runs of parts are now refused before the parser sees them.
std::string dotted_chain(std::size_t parts) {
  std::string key = "a";
  for (std::size_t i = 1; i < parts; ++i) key += ".a";
  return key;
}

TEST(Config, DeepDottedKeysAreRefusedNotACrash) {
  const std::string deep = dotted_chain(50000);
  for (const std::string& text :
       {deep + " = 1\n", "[system]\n[" + deep + "]\n",
        "[shear]\nomega = 0.1 # " + deep + "\n" + deep + " = 1\n", "x = {" + deep + " = 1}\n"}) {
    const std::string message = error_of([&] { parse_config(text, "config.toml"); });
    EXPECT_NE(message.find("more than 256 parts"), std::string::npos) << message.substr(0, 200);
  }
  Config config;
  const std::string message =
      error_of([&] { apply_override(config, "system.species=[{" + deep + " = 1}]"); });
  EXPECT_NE(message.find("more than 256 parts"), std::string::npos) << message.substr(0, 200);
}

TEST(Config, DottedDepthLimitNamesTheLine) {
  EXPECT_EQ(error_of([&] { parse_config("[shear]\n\n" + dotted_chain(257) + " = 1", "c.toml"); }),
            "c.toml:3: a dotted key or table header of more than 256 parts");
  // 256 parts reach the key check; strings and comments are not keys.
  EXPECT_NE(error_of([&] {
              parse_config(dotted_chain(256) + " = 1", "c.toml");
            }).find("unknown section 'a'"),
            std::string::npos);
  const std::string quoted = "\"" + dotted_chain(1000) + "\"";
  EXPECT_EQ(
      parse_config("[output]\ndir = " + quoted + " # " + dotted_chain(1000), "c.toml").output.dir,
      dotted_chain(1000));
  EXPECT_EQ(parse_config("[output]\ndir = \"\"\"x\\\"\n" + dotted_chain(1000) + "\"\"\"", "c.toml")
                .output.dir,
            "x\"\n" + dotted_chain(1000));
}

// --- Round trip ---------------------------------------------------------------------------------

TEST(Config, RoundTripDefaults) {
  const Config c;
  EXPECT_TRUE(same(parse_config(to_toml(c), "rt.toml"), c)) << to_toml(c);
}

TEST(Config, RoundTripAwkwardValues) {
  Config c;
  c.system.dimension = 2;
  c.system.n = 7;
  c.system.phi = 0.1 + 0.2;
  c.system.diameters = {1.0, 1.0 / 3.0, 123456789.0, 5e-324};
  c.system.species = {{1.0, 3}, {1.4, 4}};
  c.system.seed = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  c.contact.k = 1e6;
  c.contact.eta = 0.0;
  c.integrator.dt = 1e-4;
  c.neighbor.skin = 2.0 / 3.0;
  c.preparation.force_tolerance = 1e-300;
  c.preparation.max_iterations = 1;
  c.shear.gamma0 = 1e22;
  c.shear.omega = 1234.5678;  // omega dt = 0.12: resolved by the steps
  c.shear.cycles = 1e13;      // 5e14 steps, below 2^53
  c.shear.transient_cycles = 0.0;
  c.system.packing = "packings/\"odd\" name\t\xc3\xa9.bin";
  c.output.dir = "runs/\"quoted\" back\\slash\ttab\nnewline\x01 \xc3\xa9t\xc3\xa9";
  c.output.every = 123;
  ASSERT_NO_THROW(validate(c));
  const std::string text = to_toml(c);
  EXPECT_TRUE(same(parse_config(text, "rt.toml"), c)) << text;
}

TEST(Config, WritesEveryKeyInSectionOrder) {
  const std::string text = to_toml(Config{});
  const char* in_order[] = {"[system]",
                            "dimension = 3",
                            "n = 4000",
                            "phi = 0.67",
                            "diameters = [0.7, 0.8, 0.9, 1.0]",
                            "seed = 1",
                            "[contact]",
                            "k = 1.0",
                            "eta = 1.0",
                            "[integrator]",
                            "dt = 0.2",
                            "[neighbor]",
                            "skin = 0.3",
                            "[preparation]",
                            "force_tolerance = 1e-10",
                            "max_iterations = 2000000",
                            "[shear]",
                            "protocol = \"oscillatory\"",
                            "gamma0 = 1.0",
                            "omega = 0.01",
                            "cycles = 2.0",
                            "transient_cycles = 1.0",
                            "[output]",
                            "dir = \"runs/default\"",
                            "every = 0"};
  std::size_t at = 0;
  for (const char* piece : in_order) {
    const std::size_t found = text.find(piece, at);
    ASSERT_NE(found, std::string::npos) << piece << " in\n" << text;
    at = found;
  }
  EXPECT_EQ(text.find("species"), std::string::npos) << "empty species are left out";
}

TEST(Config, PackingIsWrittenOnlyWhenSet) {
  // Left out when empty: the config.toml (and the checkpoint hash) of a run without it stays.
  EXPECT_EQ(to_toml(Config{}).find("packing"), std::string::npos) << to_toml(Config{});
  Config c = parse_config("[system]\npacking = \"prepared/p.bin\"", "c.toml");
  EXPECT_EQ(c.system.packing, "prepared/p.bin");
  EXPECT_NE(to_toml(c).find("seed = 1\npacking = \"prepared/p.bin\"\n"), std::string::npos)
      << to_toml(c);
  apply_override(c, "system.packing=other.data");
  EXPECT_EQ(c.system.packing, "other.data");
  EXPECT_TRUE(same(parse_config(to_toml(c), "rt.toml"), c));
}

TEST(Config, ContactLawIsWrittenOnlyWhenNotTheDefault) {
  // "linear", the default, is left out: the config.toml, the checkpoint hash and a sweep's
  // packing names of the paper's law stay as they were before the key existed.
  EXPECT_EQ(Config{}.contact.law, "linear");
  EXPECT_EQ(to_toml(Config{}).find("law"), std::string::npos) << to_toml(Config{});
  Config c = parse_config("[contact]\nlaw = \"hertz\"", "c.toml");
  EXPECT_EQ(c.contact.law, "hertz");
  EXPECT_NE(to_toml(c).find("[contact]\nlaw = \"hertz\"\nk = 1.0\n"), std::string::npos)
      << to_toml(c);
  EXPECT_TRUE(same(parse_config(to_toml(c), "rt.toml"), c));
  apply_override(c, "contact.law=linear");
  EXPECT_EQ(to_toml(c), to_toml(Config{}));
}

TEST(Config, PackingIsOneSample) {
  Config c;
  c.system.packing = "p.bin";
  c.ensemble.samples = 2;
  try {
    validate(c);
    ADD_FAILURE() << "ensemble.samples = 2 with system.packing was accepted";
  } catch (const ConfigError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind("system.packing: one packing file is one sample", 0), 0u) << message;
  }
  c.ensemble.samples = 1;
  EXPECT_NO_THROW(validate(c));
}

TEST(Config, WritesSpeciesAsInlineTables) {
  Config c;
  c.system.n = 5;
  c.system.species = {{1.0, 2}, {1.4, 3}};
  EXPECT_NE(to_toml(c).find("species = [{diameter = 1.0, count = 2}, {diameter = 1.4, count = 3}]"),
            std::string::npos)
      << to_toml(c);
}

// --- Species ------------------------------------------------------------------------------------

TEST(Config, ResolvedSpeciesSplitsEvenly) {
  const std::vector<Species> s = resolved_species(SystemConfig{});
  ASSERT_EQ(s.size(), 4u);
  const double d[] = {0.7, 0.8, 0.9, 1.0};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(s[i].diameter, d[i]);
    EXPECT_EQ(s[i].count, 1000);
  }
}

TEST(Config, ResolvedSpeciesRemainderGoesFirst) {
  SystemConfig system;
  system.n = 10;
  const std::vector<Species> s = resolved_species(system);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].count, 3);
  EXPECT_EQ(s[1].count, 3);
  EXPECT_EQ(s[2].count, 2);
  EXPECT_EQ(s[3].count, 2);
}

TEST(Config, ResolvedSpeciesExplicit) {
  SystemConfig system;
  system.n = 5;
  system.species = {{1.0, 2}, {1.4, 3}};
  const std::vector<Species> s = resolved_species(system);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].diameter, 1.4);
  EXPECT_EQ(s[1].count, 3);
}

// --- Files --------------------------------------------------------------------------------------

class ConfigFile : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(testing::TempDir()) /
           ("granrheo_io_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::permissions(dir_ / "locked.toml", std::filesystem::perms::owner_all, ec);
    std::filesystem::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  std::filesystem::path dir_;
};

TEST_F(ConfigFile, LoadsFile) {
  const std::string path = write("ok.toml", "[shear]\ngamma0 = 0.5\n");
  EXPECT_EQ(load_config_file(path).shear.gamma0, 0.5);
}

TEST_F(ConfigFile, ErrorsNameThePath) {
  const std::string path = write("bad.toml", "[system]\nn = \"x\"\n");
  EXPECT_EQ(error_of([&] { load_config_file(path); }),
            path + ": system.n: expected an integer, got string");
  const std::string invalid = write("range.toml", "[system]\nphi = 2.0\n");
  EXPECT_EQ(error_of([&] { load_config_file(invalid); }).rfind(invalid + ": system.phi", 0), 0u);
}

TEST_F(ConfigFile, MissingFile) {
  const std::string path = (dir_ / "missing.toml").string();
  EXPECT_EQ(error_of([&] { load_config_file(path); }), path + ": no such file");
}

TEST_F(ConfigFile, Directory) {
  EXPECT_EQ(error_of([&] { load_config_file(dir_.string()); }),
            dir_.string() + ": is a directory, expected a TOML file");
}

TEST_F(ConfigFile, Unreadable) {
  if (::geteuid() == 0) GTEST_SKIP() << "root can read any file";
  const std::string path = write("locked.toml", "");
  std::filesystem::permissions(path, std::filesystem::perms::none);
  const std::string message = error_of([&] { load_config_file(path); });
  EXPECT_NE(message.find(path + ": cannot open for reading"), std::string::npos) << message;
}

}  // namespace
}  // namespace granrheo::io
