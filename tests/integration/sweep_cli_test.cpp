// granrheo sweep end to end: every way of running a point gives the same bits, a killed point
// continues from its checkpoint, a bad point fails alone, and MPI ranks give the local tables.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/cli.hpp"

namespace granrheo::testing {
namespace {

namespace fs = std::filesystem;

// The small sweep of every integration test (small-sweep.toml): 2 amplitudes x 2 packings of
// 500 grains, one cycle at omega = 0.1.
const std::string kSmallSweep =
    read_file(fs::path(GRANRHEO_SOURCE_DIR) / "tests" / "integration" / "small-sweep.toml");

CliResult granrheo(const std::string& arguments) {
  return run_binary(GRANRHEO_BINARY, "granrheo_sweep_cli", arguments);
}

fs::path write_sweep(const std::string& name, const std::string& text) {
  const fs::path path = scratch("granrheo_sweep_cli", name + ".toml");
  std::ofstream(path) << text;
  return path;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.push_back(field);
      field.clear();
    } else {
      field += c;
    }
  }
  fields.push_back(field);
  return fields;
}

// sweep.csv without its timing columns (steps_per_s, wall_time_s: the machine's speed).
std::string physics_of_table(const fs::path& table) {
  std::istringstream in(read_file(table));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split(line);
  std::vector<bool> keep;
  for (const std::string& column : header) {
    keep.push_back(column != "steps_per_s" && column != "wall_time_s");
  }
  std::string out;
  auto add = [&](const std::vector<std::string>& fields) {
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (i < keep.size() && keep[i]) out += fields[i] + "|";
    }
    out += "\n";
  };
  add(header);
  while (std::getline(in, line)) add(split(line));
  return out;
}

// The files of a run that the physics decides.
void expect_same_runs(const fs::path& a, const fs::path& b) {
  for (const char* file : {"timeseries.csv", "analysis.csv", "lissajous.csv"}) {
    ASSERT_TRUE(fs::exists(a / file)) << (a / file);
    EXPECT_EQ(read_file(a / file), read_file(b / file)) << file << " of " << a << " and " << b;
  }
}

std::vector<std::string> point_names(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir / "points")) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(SweepCli, TwoJobsAndPointsRunAloneGiveTheSameBits) {
  const fs::path sweep = write_sweep("small", kSmallSweep);
  const fs::path pooled = scratch("granrheo_sweep_cli", "pooled");
  const fs::path alone = scratch("granrheo_sweep_cli", "alone");
  const fs::path store = scratch("granrheo_sweep_cli", "store");
  const CliResult pool =
      granrheo("sweep " + sweep.string() + " --jobs 2 --quiet --out " + pooled.string());
  ASSERT_EQ(pool.exit_code, 0) << pool.stderr_text;
  // The points alone keep their packings in a store of their own (--packings).
  for (int i = 0; i < 4; ++i) {
    const CliResult point =
        granrheo("sweep " + sweep.string() + " --quiet --out " + alone.string() + " --point " +
                 std::to_string(i) + " --packings " + store.string());
    ASSERT_EQ(point.exit_code, 0) << point.stderr_text;
  }
  EXPECT_FALSE(fs::exists(alone / "packings"));
  // Another sweep directory with the same store prepares nothing.
  const fs::path reuse = scratch("granrheo_sweep_cli", "reuse");
  const CliResult reused = granrheo("sweep " + sweep.string() + " --out " + reuse.string() +
                                    " --point 0 --packings " + store.string());
  ASSERT_EQ(reused.exit_code, 0) << reused.stderr_text;
  EXPECT_EQ(reused.stderr_text.find("sweep: prepared"), std::string::npos) << reused.stderr_text;
  ASSERT_EQ(granrheo("collect --quiet " + alone.string()).exit_code, 0);
  const std::vector<std::string> names = point_names(pooled);
  ASSERT_EQ(names.size(), 4u);
  EXPECT_EQ(names, point_names(alone));
  for (const std::string& name : names) {
    expect_same_runs(pooled / "points" / name, alone / "points" / name);
  }
  EXPECT_EQ(read_file(pooled / "points.csv"), read_file(alone / "points.csv"));
  EXPECT_EQ(read_file(pooled / "summary.csv"), read_file(alone / "summary.csv"));
  EXPECT_EQ(physics_of_table(pooled / "sweep.csv"), physics_of_table(alone / "sweep.csv"));

  // Points of one seed share one packing, prepared once: 2 packings for 4 points.
  for (const fs::path& packings : {pooled / "packings", store}) {
    int count = 0;
    for (const auto& entry : fs::directory_iterator(packings)) {
      count += entry.path().extension() == ".packing";
    }
    EXPECT_EQ(count, 2) << packings;
  }
  const std::string summary = read_file(pooled / "points" / names[0] / "summary.json");
  EXPECT_NE(summary.find("\"packing\": \"" + fs::absolute(pooled).string() + "/packings/"),
            std::string::npos)
      << summary;

  // A point is an ordinary run: its config.toml run by hand, preparing its own packing with
  // FIRE, gives the same bits.
  const fs::path by_hand = scratch("granrheo_sweep_cli", "by_hand");
  const CliResult run =
      granrheo("run --quiet " + (pooled / "points" / names[0] / "config.toml").string() +
               " --set 'system.packing=\"\"' --out " + by_hand.string());
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_EQ(read_file(by_hand / "summary.json").find("\"packing\""), std::string::npos);
  expect_same_runs(pooled / "points" / names[0], by_hand);

  // Run again, the sweep finds every point done and changes nothing.
  const std::string before = read_file(pooled / "points" / names[0] / "timeseries.csv");
  const CliResult again =
      granrheo("sweep " + sweep.string() + " --jobs 2 --out " + pooled.string());
  EXPECT_EQ(again.exit_code, 0) << again.stderr_text;
  EXPECT_NE(again.stderr_text.find("4 points, 0 to run"), std::string::npos) << again.stderr_text;
  EXPECT_EQ(read_file(pooled / "points" / names[0] / "timeseries.csv"), before);
  fs::remove_all(pooled);
  fs::remove_all(alone);
  fs::remove_all(store);
  fs::remove_all(reuse);
  fs::remove_all(by_hand);
}

TEST(SweepCli, APointWithABadValueFailsAloneAndIsNamed) {
  const fs::path sweep = write_sweep("bad", R"(
[set]
"system.n" = 500
"shear.cycles" = 0.5
"shear.transient_cycles" = 0.0
"shear.omega" = 0.1
[sweep]
"system.phi" = [0.67, 1.5]
)");
  const fs::path dir = scratch("granrheo_sweep_cli", "bad");
  const CliResult result = granrheo("sweep " + sweep.string() + " --out " + dir.string());
  EXPECT_EQ(result.exit_code, 1) << result.stderr_text;
  EXPECT_NE(result.stderr_text.find("1 point(s) failed: phi=1.5_seed=1"), std::string::npos)
      << result.stderr_text;
  const std::string table = read_file(dir / "sweep.csv");
  EXPECT_NE(table.find("phi=0.67_seed=1,0,1,0.67,done,0,,"), std::string::npos) << table;
  EXPECT_NE(table.find("phi=1.5_seed=1,0,1,1.5,failed,2,\"system.phi: expected 0 < phi < 1"),
            std::string::npos)
      << table;
  fs::remove_all(dir);
}

TEST(SweepCli, BadInputIsOneLineAndWritesNothing) {
  const fs::path dir = scratch("granrheo_sweep_cli", "nothing");
  const fs::path unknown = write_sweep("unknown", "[sweep]\n\"shear.gamma\" = [1.0]\n");
  CliResult result = granrheo("sweep " + unknown.string() + " --out " + dir.string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.stderr_text.find("unknown key 'shear.gamma'"), std::string::npos)
      << result.stderr_text;
  EXPECT_EQ(std::count(result.stderr_text.begin(), result.stderr_text.end(), '\n'), 1)
      << result.stderr_text;
  EXPECT_FALSE(fs::exists(dir));

  const fs::path sweep = write_sweep("small", kSmallSweep);
  result = granrheo("sweep " + sweep.string() + " --point 4 --out " + dir.string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.stderr_text.find("--point: expected an index from 0 to 3"), std::string::npos)
      << result.stderr_text;
  result = granrheo("sweep " + sweep.string() + " --dry-run --out " + dir.string());
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.stdout_text.find("0,gamma0=0.01_seed=1,pending,315,500,"), std::string::npos)
      << result.stdout_text;
  EXPECT_FALSE(fs::exists(dir));

  // A directory that holds another sweep is refused.
  ASSERT_EQ(
      granrheo("sweep " + sweep.string() + " --quiet --point 0 --out " + dir.string()).exit_code,
      0);
  const fs::path other = write_sweep("other", std::string(kSmallSweep) + "\"shear.cycles\" = 1\n");
  std::string text = kSmallSweep;
  text.replace(text.find("\"system.n\" = 500"), 16, "\"system.n\" = 600");
  const fs::path changed = write_sweep("changed", text);
  result = granrheo("sweep " + changed.string() + " --out " + dir.string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.stderr_text.find("holds another sweep"), std::string::npos)
      << result.stderr_text;
  fs::remove_all(dir);
}

// Starts `command` through the shell without waiting; returns its pid, which is the command's
// own (the shell execs it), so that signals sent by pattern reach no shell.
pid_t start(const std::string& command) {
  const std::string exec = "exec " + command;
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", exec.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

int wait_for(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Points of 500 grains at omega = 0.1 of the given cycles (zipped), checkpointing every 200
// steps: 60 cycles are 18850 steps, far from done when the first checkpoint appears.
std::string long_sweep(const std::string& cycles) {
  return "[set]\n\"system.n\" = 500\n\"shear.omega\" = 0.1\n\"shear.transient_cycles\" = 0.0\n"
         "\"output.checkpoint_every\" = 200\n[sweep]\n\"shear.cycles\" = " +
         cycles + "\ncombine = \"zip\"\n";
}

// Waits on a condition, not a time: the file's appearance (within 10 minutes).
bool wait_for_file(const fs::path& file) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  while (!fs::exists(file) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return fs::exists(file);
}

TEST(SweepCli, APointKilledMidRunContinuesFromItsCheckpointToTheSameBits) {
  // Point 0 is long (18850 steps, checkpoints every 200), point 1 short. Longest first, one job:
  // point 0 runs first and is killed with SIGKILL once its first checkpoint exists, far from its
  // end; the sweep finishes point 1, records point 0 as failed, and the second run continues
  // point 0 from its checkpoint.
  const fs::path sweep = write_sweep("kill", long_sweep("[60.0, 0.5]"));
  const fs::path killed = scratch("granrheo_sweep_cli", "killed");
  const fs::path whole = scratch("granrheo_sweep_cli", "whole");
  const std::string long_point = "cycles=60_seed=1";
  const pid_t sweep_pid =
      start(std::string(GRANRHEO_BINARY) + " sweep " + sweep.string() + " --jobs 1 --quiet --out " +
            killed.string() + " 2> " + (killed.string() + ".err"));
  ASSERT_TRUE(wait_for_file(killed / "points" / long_point / "checkpoint.bin"));
  // "[-]-out" matches the point's "--out" but not this shell's own command line.
  const std::string kill = "pkill -KILL -f -- '[-]-out " + killed.string() + " --point 0 '";
  ASSERT_EQ(std::system(kill.c_str()), 0);
  EXPECT_EQ(wait_for(sweep_pid), 1) << read_file(killed.string() + ".err");
  const std::string table = read_file(killed / "sweep.csv");
  EXPECT_NE(table.find(long_point + ",0,1,60,failed,137,killed by SIGKILL"), std::string::npos)
      << table;
  EXPECT_NE(table.find("cycles=0.5_seed=1,0,1,0.5,done"), std::string::npos) << table;

  const CliResult resumed =
      granrheo("sweep " + sweep.string() + " --jobs 1 --out " + killed.string());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.stderr_text;
  EXPECT_NE(resumed.stderr_text.find("2 points, 1 to run"), std::string::npos)
      << resumed.stderr_text;
  const CliResult uninterrupted =
      granrheo("sweep " + sweep.string() + " --jobs 1 --quiet --out " + whole.string());
  ASSERT_EQ(uninterrupted.exit_code, 0) << uninterrupted.stderr_text;
  expect_same_runs(killed / "points" / long_point, whole / "points" / long_point);
  EXPECT_EQ(read_file(killed / "summary.csv"), read_file(whole / "summary.csv"));
  EXPECT_EQ(physics_of_table(killed / "sweep.csv"), physics_of_table(whole / "sweep.csv"));
  fs::remove_all(killed);
  fs::remove_all(whole);
}

TEST(SweepCli, ASweepReachedByAnotherPathContinuesItsPoints) {
  // The same directory spelled "DIR" and "DIR/./", reached from another current directory: one
  // sweep, whose started point continues rather than being refused as another config.
  const fs::path sweep = write_sweep("small", kSmallSweep);
  const fs::path dir = scratch("granrheo_sweep_cli", "paths");
  ASSERT_EQ(
      granrheo("sweep " + sweep.string() + " --quiet --point 0 --out " + dir.string()).exit_code,
      0);
  const fs::path point = dir / "points" / "gamma0=0.01_seed=1";
  const std::string before = read_file(point / "timeseries.csv");
  fs::remove(point / "summary.json");  // as if it had been stopped before its end
  const CliResult again = run_binary(
      "cd " + dir.parent_path().string() + " && " + GRANRHEO_BINARY, "granrheo_sweep_cli",
      "sweep " + sweep.string() + " --point 0 --out " + dir.filename().string() + "/./");
  EXPECT_EQ(again.exit_code, 0) << again.stderr_text;
  EXPECT_NE(again.stderr_text.find("continuing"), std::string::npos) << again.stderr_text;
  EXPECT_EQ(read_file(point / "timeseries.csv"), before);
  fs::remove_all(dir);
}

TEST(SweepCli, AStopThatAlsoReachesThePointsEndsThemWithACheckpoint) {
  // Slurm's scancel signals every process of a job: the sweep and its point both get SIGTERM,
  // and the point gets the sweep's forwarded stop besides. It must stop with its checkpoint,
  // not be killed by a second request, and the sweep continue it afterwards to the same bits.
  const fs::path sweep = write_sweep("stop", long_sweep("[60.0]"));
  const fs::path stopped = scratch("granrheo_sweep_cli", "stopped");
  const pid_t sweep_pid =
      start(std::string(GRANRHEO_BINARY) + " sweep " + sweep.string() + " --jobs 1 --out " +
            stopped.string() + " 2> " + (stopped.string() + ".err"));
  const fs::path point = stopped / "points" / "cycles=60_seed=1";
  ASSERT_TRUE(wait_for_file(point / "checkpoint.bin"));
  const std::string term = "pkill -TERM -f -- '[-]-out " + stopped.string() + "'";
  ASSERT_EQ(std::system(term.c_str()), 0);
  EXPECT_EQ(wait_for(sweep_pid), 143) << read_file(stopped.string() + ".err");
  const std::string log = read_file(stopped / "logs" / "cycles=60_seed=1.log");
  EXPECT_NE(log.find("checkpoint"), std::string::npos) << log;
  EXPECT_NE(read_file(stopped / "sweep.csv").find("cycles=60_seed=1,0,1,60,interrupted,0,"),
            std::string::npos)
      << read_file(stopped / "sweep.csv");
  const CliResult resumed =
      granrheo("sweep " + sweep.string() + " --jobs 1 --out " + stopped.string());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.stderr_text;
  const fs::path whole = scratch("granrheo_sweep_cli", "whole_stop");
  ASSERT_EQ(granrheo("run --quiet " + (point / "config.toml").string() + " --out " + whole.string())
                .exit_code,
            0);
  expect_same_runs(point, whole);
  fs::remove_all(stopped);
  fs::remove_all(whole);
}

TEST(SweepCli, MpiRanksGiveTheLocalTables) {
  if (std::string(GRANRHEO_MPIEXEC).empty()) {
    GTEST_SKIP() << "built without MPI (libopenmpi-dev not found by CMake)";
  }
  const fs::path sweep = write_sweep("small", kSmallSweep);
  const fs::path local = scratch("granrheo_sweep_cli", "local");
  const fs::path ranks = scratch("granrheo_sweep_cli", "ranks");
  ASSERT_EQ(
      granrheo("sweep " + sweep.string() + " --jobs 2 --quiet --out " + local.string()).exit_code,
      0);
  const std::string as_root = geteuid() == 0 ? " --allow-run-as-root" : "";
  const std::string command = std::string(GRANRHEO_MPIEXEC) + as_root + " --oversubscribe -np 2 " +
                              GRANRHEO_BINARY + " sweep " + sweep.string() + " --out " +
                              ranks.string();
  const CliResult mpi = run_binary("", "granrheo_sweep_cli_mpi", command);
  ASSERT_EQ(mpi.exit_code, 0) << mpi.stderr_text;
  EXPECT_NE(mpi.stderr_text.find("on 2 MPI ranks"), std::string::npos) << mpi.stderr_text;
  for (const std::string& name : point_names(local)) {
    expect_same_runs(local / "points" / name, ranks / "points" / name);
  }
  EXPECT_EQ(read_file(local / "summary.csv"), read_file(ranks / "summary.csv"));
  EXPECT_EQ(physics_of_table(local / "sweep.csv"), physics_of_table(ranks / "sweep.csv"));
  fs::remove_all(local);
  fs::remove_all(ranks);
}

}  // namespace
}  // namespace granrheo::testing
