// A sweep's state read off its directory, and its tables: sweep.csv per point, summary.csv with
// the mean and standard error over the samples.
#include "sweep/results.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "../../support/cli.hpp"
#include "io/durable_file.hpp"
#include "sweep/sweep_file.hpp"

namespace granrheo::sweep {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

std::vector<std::string> lines_of(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A completed oscillatory point's summary.json, as the run writes it (io/summary.cpp).
void complete(const fs::path& dir, const std::string& name, double g_storage) {
  const nlohmann::json summary = {
      {"status", "completed"},
      {"S_max_last_cycle", 0.5},
      {"S_min_last_cycle", -0.5},
      {"steps_per_s", 1000.0},
      {"wall_time_s", 2.0},
      {"analysis", {{"ensemble", {{"G_storage", g_storage}, {"G_loss", 0.25}}}}}};
  write(point_path(dir, name) / "summary.json", summary.dump());
}

TEST(SweepResults, TheStateOfAPointComesFromItsFiles) {
  const fs::path dir = granrheo::testing::scratch("granrheo_sweep", "state");
  EXPECT_EQ(point_outcome(dir, "p").status, Status::pending);
  write(point_path(dir, "p") / "config.toml", "");
  EXPECT_EQ(point_outcome(dir, "p").status, Status::interrupted);
  record_failure(dir, "p", 137, "killed by SIGKILL");
  const Outcome failed = point_outcome(dir, "p");
  EXPECT_EQ(failed.status, Status::failed);
  EXPECT_EQ(failed.exit_code, 137);
  EXPECT_EQ(failed.reason, "killed by SIGKILL");
  complete(dir, "p", 1.0);
  // A completed run wins over an older failure record.
  EXPECT_EQ(point_outcome(dir, "p").status, Status::done);
  clear_failure(dir, "p");
  EXPECT_FALSE(fs::exists(failure_path(dir, "p")));
  // A run that failed on its own, with no record: its summary says why.
  write(point_path(dir, "q") / "summary.json",
        R"({"status": "failed", "samples": [{"error": "the packing blew up"}]})");
  EXPECT_EQ(point_outcome(dir, "q").status, Status::failed);
  EXPECT_EQ(point_outcome(dir, "q").reason, "the packing blew up");
  fs::remove_all(dir);
}

TEST(SweepResults, TheLastErrorLineOfALogWithoutTheProgramsPrefix) {
  const fs::path dir = granrheo::testing::scratch("granrheo_sweep", "log");
  write(dir / "a.log",
        "granrheo: 1 sample\n  10.0%  t = 1\r  20.0%  t = 2\ngranrheo: error: system.phi: bad\n"
        "granrheo: wrote nothing\n");
  EXPECT_EQ(last_error_line(dir / "a.log"), "system.phi: bad");
  write(dir / "b.log", "granrheo: something\nlast words\n");
  EXPECT_EQ(last_error_line(dir / "b.log"), "last words");
  fs::remove_all(dir);
}

TEST(SweepResults, TablesHoldEveryPointAndTheSampleMeanWithItsStandardError) {
  const fs::path dir = granrheo::testing::scratch("granrheo_sweep", "tables");
  const Sweep sweep = parse_sweep(R"(
[sweep]
"shear.gamma0" = [0.1, 1.0]
samples = 2
)",
                                  "test.toml", dir.string());
  fs::create_directories(dir);
  io::write_file_atomically((dir / "sweep.json").string(), describe(sweep).dump(2));
  ASSERT_EQ(sweep.points.size(), 4u);
  complete(dir, sweep.points[0].name, 1.0);
  complete(dir, sweep.points[1].name, 3.0);
  complete(dir, sweep.points[2].name, 5.0);
  record_failure(dir, sweep.points[3].name, 2, "system.phi: bad, really");

  const Collected collected = collect(dir);
  EXPECT_EQ(collected.points, 4);
  EXPECT_EQ(collected.done, 3);
  EXPECT_EQ(collected.failed, 1);
  EXPECT_EQ(collected.failed_names, std::vector<std::string>{sweep.points[3].name});

  const std::vector<std::string> rows = lines_of(dir / "sweep.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0],
            "index,name,sample,seed,shear.gamma0,status,exit_code,reason,S_max,S_min,G_storage,"
            "G_loss,steps_per_s,wall_time_s");
  EXPECT_EQ(rows[1], "0,gamma0=0.1_seed=1,0,1,0.1,done,0,,0.5,-0.5,1,0.25,1000,2");
  EXPECT_EQ(rows[4], "3,gamma0=1_seed=2,1,2,1,failed,2,\"system.phi: bad, really\",,,,,,");

  const std::vector<std::string> summary = lines_of(dir / "summary.csv");
  ASSERT_EQ(summary.size(), 3u);
  EXPECT_EQ(summary[0],
            "combination,shear.gamma0,samples,done,failed,S_max,S_max_sem,S_min,S_min_sem,"
            "G_storage,G_storage_sem,G_loss,G_loss_sem");
  // G' of samples 1 and 3: mean 2, standard error sqrt(((1-2)^2 + (3-2)^2) / (2-1) / 2) = 1.
  EXPECT_EQ(summary[1], "0,0.1,2,2,0,0.5,0,-0.5,0,2,1,0.25,0");
  // One sample done: its value, and no standard error.
  EXPECT_EQ(summary[2], "1,1,2,1,1,0.5,,-0.5,,5,,0.25,");
  fs::remove_all(dir);
}

TEST(SweepResults, NoSweepInTheDirectoryIsAnError) {
  const fs::path dir = granrheo::testing::scratch("granrheo_sweep", "empty");
  fs::create_directories(dir);
  EXPECT_THROW(collect(dir), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace granrheo::sweep
