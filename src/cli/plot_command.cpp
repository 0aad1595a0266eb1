#include "cli/plot_command.hpp"

#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/sweep_farm.hpp"
#include "io/timeseries_reader.hpp"

extern char** environ;

namespace granrheo::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kPython = "/usr/bin/python3";
constexpr const char* kScript = "plot_runs.py";
constexpr const char* kSweepScript = "plot_sweep.py";

}  // namespace

std::string default_figure(const std::string& protocol) {
  if (protocol == "steady") return "flow_curve";
  if (protocol == "relaxation") return "relaxation";
  if (protocol == "amplitude-sweep" || protocol == "frequency-sweep") return "moduli";
  return "lissajous";
}

namespace {

std::vector<fs::path> script_candidates(const char* script) {
  std::vector<fs::path> candidates;
  if (const char* dir = std::getenv("GRANRHEO_SCRIPTS"); dir != nullptr && *dir != '\0') {
    candidates.push_back(fs::path(dir) / script);
  }
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    const fs::path exe_dir = exe.parent_path();
    candidates.push_back(exe_dir / "../../../scripts" / script);     // build/src/cli/granrheo
    candidates.push_back(exe_dir / "../../../../scripts" / script);  // build/<preset>/src/cli
  }
  candidates.push_back(fs::path(GRANRHEO_SOURCE_DIR) / "scripts" / script);
  return candidates;
}

std::optional<fs::path> find_script(const char* script) {
  for (const fs::path& candidate : script_candidates(script)) {
    std::error_code error;
    if (fs::is_regular_file(candidate, error)) return fs::weakly_canonical(candidate, error);
  }
  return std::nullopt;
}

// Runs argv[0] with the arguments directly (no shell, so paths need no quoting); returns its exit
// status, or -1 with errno-style `spawn_error` if it could not be started.
int run_process(const std::vector<std::string>& args, int& spawn_error) {
  std::vector<char*> argv;
  for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  spawn_error = posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
  if (spawn_error != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Runs /usr/bin/python3 SCRIPT ARGS; returns 0, 2 (the script's bad input, its own one-line
// error) or 1 (any other failure, said in one line).
int run_script(const char* name, const std::vector<std::string>& script_args) {
  const std::optional<fs::path> script = find_script(name);
  if (!script) {
    std::string searched;
    for (const fs::path& candidate : script_candidates(name)) {
      searched += (searched.empty() ? "" : ", ") + candidate.lexically_normal().string();
    }
    fmt::print(stderr, "granrheo: error: cannot find {} (looked in {}; set GRANRHEO_SCRIPTS)\n",
               name, searched);
    return 1;
  }
  std::vector<std::string> args{kPython, script->string()};
  args.insert(args.end(), script_args.begin(), script_args.end());
  int spawn_error = 0;
  const int status = run_process(args, spawn_error);
  if (status < 0) {
    fmt::print(stderr, "granrheo: error: cannot run {}: {}\n", kPython,
               std::strerror(spawn_error != 0 ? spawn_error : errno));
    return 1;
  }
  if (status != 0) return status == 2 ? 2 : 1;
  return 0;
}

// A sweep directory: its tables are collected afresh, then each result is drawn against each
// axis (scripts/plot_sweep.py), which prints the files it wrote.
int plot_sweep(const PlotOptions& options) {
  const fs::path dir = options.run_dirs.front();
  try {
    collect_tables(dir);
  } catch (const std::exception& failure) {
    fmt::print(stderr, "granrheo: error: {}\n", failure.what());
    return 2;
  }
  const fs::path png = options.output ? fs::path(*options.output) : dir / "sweep.png";
  if (png.extension() != ".png") {
    fmt::print(stderr,
               "granrheo: error: --out: expected a file name ending in .png (the PDF goes next "
               "to it), got '{}'\n",
               png.string());
    return 2;
  }
  std::vector<std::string> args{"--out=" + png.string()};
  if (options.title) args.push_back("--title=" + *options.title);
  args.emplace_back("--");
  args.push_back(dir.string());
  return run_script(kSweepScript, args);
}

}  // namespace

int plot_command(const PlotOptions& options) {
  if (options.run_dirs.size() == 1 &&
      fs::exists(fs::path(options.run_dirs.front()) / "sweep.json")) {
    return plot_sweep(options);
  }
  fs::path png;
  try {
    // The C++ reader checks the runs first, so that bad input gets the same one-line errors (with
    // file and line) as `granrheo fit`, rather than a Python traceback.
    std::string protocol;
    for (const std::string& dir : options.run_dirs) {
      const std::string own = io::read_run(dir).config.config.shear.protocol;
      if (protocol.empty()) protocol = own;
      // One figure is one kind of plot: a Lissajous curve and a flow curve share no axes.
      if (own != protocol) {
        throw io::ConfigError(
            fmt::format("{}: shear.protocol is '{}' but {} is '{}'; a figure draws one protocol",
                        dir, own, options.run_dirs.front(), protocol));
      }
    }
    png = options.output ? fs::path(*options.output)
                         : fs::path(options.run_dirs.front()) /
                               fmt::format("{}.png", default_figure(protocol));
    if (png.extension() != ".png") {
      throw io::ConfigError(fmt::format(
          "--out: expected a file name ending in .png (the PDF goes next to it), got '{}'",
          png.string()));
    }
  } catch (const io::ConfigError& error) {
    fmt::print(stderr, "granrheo: error: {}\n", error.what());
    return 2;
  }
  std::error_code error;
  if (png.has_parent_path()) fs::create_directories(png.parent_path(), error);

  // "--opt=value" and "--" before the directories, so that a title or a path starting with '-'
  // is not taken for an option by argparse.
  std::vector<std::string> args{"--out=" + png.string(), "--quiet"};
  if (options.title) args.push_back("--title=" + *options.title);
  if (options.all) args.emplace_back("--all");
  args.emplace_back("--");
  args.insert(args.end(), options.run_dirs.begin(), options.run_dirs.end());
  if (const int status = run_script(kScript, args); status != 0) return status;
  fmt::print("{}\n", png.string());
  return 0;
}

}  // namespace granrheo::cli
