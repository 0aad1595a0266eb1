// libFuzzer target for the config reader (io/config.hpp).
//
// The input is a config file, read the way `granrheo run FILE --set A --set B` reads one
// (cli/run_command.cpp): parsed over the defaults and validated, the overrides applied, validated
// again. TOML text cannot hold a NUL byte, so the bytes after the first NUL are overrides, one
// per NUL-separated piece; an input without a NUL is a file alone.
//
// The reader's contract (io/config.hpp): a ConfigError with one non-empty line, or a valid config
// that is safe to hand to the run. Safe here means what the run does with it before any grain
// exists: it writes config.toml (to_toml), which must read back to the same text, and it counts
// steps and output rows (protocol::total_steps, auto_output_every), which must be defined (the
// build has UBSan) and not negative. Anything else is a finding: another exception, a broken
// contract (both abort with a message), a crash or a sanitizer report.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>
#include <typeinfo>

#include "cli/setup.hpp"
#include "io/config.hpp"
#include "protocol/run_driver.hpp"

namespace {

using granrheo::io::Config;
using granrheo::io::ConfigError;

[[noreturn]] void finding(std::string_view what, std::string_view detail) {
  std::fprintf(stderr, "fuzz_config finding: %.*s: %.*s\n", static_cast<int>(what.size()),
               what.data(), static_cast<int>(detail.size()), detail.data());
  std::abort();
}

// The file part and the overrides of one input, resolved as cli/run_command.cpp does.
Config resolve(std::string_view input) {
  std::size_t nul = input.find('\0');
  Config config = granrheo::io::parse_config(std::string(input.substr(0, nul)), "fuzz.toml");
  while (nul != std::string_view::npos && nul < input.size()) {
    const std::size_t begin = nul + 1;
    nul = input.find('\0', begin);
    granrheo::io::apply_override(config, std::string(input.substr(begin, nul - begin)));
  }
  granrheo::io::validate(config);
  return config;
}

void check_valid_config(const Config& config) {
  const std::string written = granrheo::io::to_toml(config);
  std::string rewritten;
  try {
    rewritten = granrheo::io::to_toml(granrheo::io::parse_config(written, "config.toml"));
  } catch (const ConfigError& error) {
    finding("a valid config's config.toml is refused", error.what());
  }
  if (rewritten != written) finding("config.toml does not read back to itself", written);

  const granrheo::protocol::ShearRun run = granrheo::cli::shear_run(config);
  if (granrheo::protocol::total_steps(run) < 0) finding("negative step count", written);
  // output.every = 0 means about 1000 rows per cycle of a single-frequency protocol: an
  // interval of k = round(s / 1000) steps for s steps per cycle gives s / k rows, 667 to 2000 of
  // them (any number below when k = 1). Other protocols: at least one step.
  const auto every = static_cast<double>(granrheo::protocol::auto_output_every(run));
  if (!(every >= 1.0)) finding("output interval below one step", written);
  const std::string& protocol = config.shear.protocol;
  if (protocol == "oscillatory" || protocol == "amplitude-sweep") {
    const double rows_per_cycle = run.strain.period() / run.dt / every;
    if (!(rows_per_cycle <= 2000.0 && (every == 1.0 || rows_per_cycle >= 666.0))) {
      finding("output interval is not about 1000 rows per cycle", written);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  try {
    check_valid_config(resolve(input));
  } catch (const ConfigError& error) {
    const std::string_view message = error.what();
    if (message.empty() || message.find_first_of("\r\n") != std::string_view::npos) {
      finding("ConfigError message is not one line", message);
    }
  } catch (const std::exception& error) {
    finding(typeid(error).name(), error.what());
  }
  return 0;
}
