// `granrheo prepare` and `system.packing`, as a user runs them: a run from a prepared packing
// gives the same timeseries.csv and analysis.csv as a run that prepared in-process, and resumes
// from its checkpoint as any run; a run from a LAMMPS data file of export-lammps shears; a bad
// packing file (missing, corrupted, not fitting the config), or one with ensemble.samples > 1,
// is refused with one line naming system.packing, exit code 2 and nothing written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../../support/cli.hpp"

namespace {

namespace fs = std::filesystem;
using granrheo::testing::CliResult;
using granrheo::testing::read_file;

const std::string kSmall =
    "--set system.n=500 --set shear.cycles=0.2 --set shear.transient_cycles=0 "
    "--set shear.omega=0.1 --quiet";

CliResult granrheo_cli(const std::string& arguments) {
  return granrheo::testing::run_binary(GRANRHEO_BINARY, "granrheo_prepare_cli", arguments);
}

fs::path scratch(const std::string& name) {
  return granrheo::testing::scratch("granrheo_prepare_cli", name);
}

// A packing file of the small system, prepared once per test case.
fs::path prepared(const std::string& extra = "") {
  const fs::path file = scratch("packing.bin");
  const CliResult made =
      granrheo_cli("prepare " + kSmall + " " + extra + " --out " + file.string());
  EXPECT_EQ(made.exit_code, 0) << made.stderr_text;
  return file;
}

void expect_refused(const CliResult& result, const std::string& what, const fs::path& out) {
  EXPECT_EQ(result.exit_code, 2) << result.stderr_text;
  EXPECT_NE(result.stderr_text.find("system.packing"), std::string::npos) << result.stderr_text;
  EXPECT_NE(result.stderr_text.find(what), std::string::npos) << result.stderr_text;
  EXPECT_EQ(result.stderr_text.find('\n'), result.stderr_text.size() - 1) << result.stderr_text;
  EXPECT_FALSE(fs::exists(out)) << out;
}

TEST(PrepareCli, RunFromAPreparedPackingIsBitIdentical) {
  const fs::path file = prepared();
  const fs::path plain = scratch("plain");
  const fs::path given = scratch("given");
  ASSERT_EQ(granrheo_cli("run " + kSmall + " --out " + plain.string()).exit_code, 0);
  // Two threads here, one (the default below 3000 grains) for the plain run: the same bits.
  const CliResult run =
      granrheo_cli("run " + kSmall + " --threads 2 --set system.seed=99 " +
                   "--set system.packing=" + file.string() + " --out " + given.string());
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  for (const char* name : {"timeseries.csv", "analysis.csv"}) {
    const std::string expected = read_file(plain / name);
    EXPECT_FALSE(expected.empty()) << name;
    EXPECT_EQ(read_file(given / name), expected) << name;
  }
  const auto summary = nlohmann::json::parse(read_file(given / "summary.json"));
  EXPECT_EQ(summary["preparation"]["packing"], file.string());
  const auto fire = nlohmann::json::parse(read_file(plain / "summary.json"))["preparation"];
  EXPECT_EQ(summary["preparation"]["iterations"], fire["iterations"]);
  EXPECT_EQ(summary["preparation"]["max_force"], fire["max_force"]);
  EXPECT_EQ(summary["preparation"]["converged"], fire["converged"]);
  EXPECT_NE(read_file(given / "config.toml").find("packing = \"" + file.string() + "\""),
            std::string::npos);
}

TEST(PrepareCli, ResumesARunFromAPackingFromItsCheckpoint) {
  const fs::path file = prepared();
  const fs::path whole = scratch("whole");
  const fs::path split = scratch("split");
  const std::string packing = " --set system.packing=" + file.string();
  ASSERT_EQ(granrheo_cli("run " + kSmall + packing + " --out " + whole.string()).exit_code, 0);
  ASSERT_EQ(granrheo_cli("run " + kSmall + packing + " --stop-at-step 30 --out " + split.string())
                .exit_code,
            3);
  // The checkpoint holds the grains: the packing file is no longer needed.
  fs::remove(file);
  const CliResult resumed = granrheo_cli("run --quiet --resume " + split.string());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.stderr_text;
  EXPECT_EQ(read_file(split / "timeseries.csv"), read_file(whole / "timeseries.csv"));
  EXPECT_EQ(read_file(split / "analysis.csv"), read_file(whole / "analysis.csv"));
}

TEST(PrepareCli, RunsFromAnExportedLammpsDataFile) {
  const fs::path data = scratch("packing.data");
  const fs::path out = scratch("lammps");
  ASSERT_EQ(granrheo_cli("export-lammps " + kSmall + " --out " + data.string()).exit_code, 0);
  const CliResult run = granrheo_cli("run " + kSmall + " --set system.packing=" + data.string() +
                                     " --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const auto summary = nlohmann::json::parse(read_file(out / "summary.json"));
  EXPECT_EQ(summary["status"], "completed");
  EXPECT_EQ(summary["preparation"]["packing"], data.string());
  EXPECT_TRUE(summary["preparation"]["iterations"].is_null());
  EXPECT_TRUE(summary["preparation"]["converged"].is_null());
  EXPECT_FALSE(read_file(out / "timeseries.csv").empty());
}

TEST(PrepareCli, ExportLammpsWritesTheGrainsOfThePackingFile) {
  const fs::path file = prepared();
  const fs::path plain = scratch("plain.data");
  const fs::path given = scratch("given.data");
  ASSERT_EQ(granrheo_cli("export-lammps " + kSmall + " --out " + plain.string()).exit_code, 0);
  const CliResult exported =
      granrheo_cli("export-lammps " + kSmall + " --set system.packing=" + file.string() +
                   " --out " + given.string());
  ASSERT_EQ(exported.exit_code, 0) << exported.stderr_text;
  // The same file but for the title line, which says where the grains came from.
  const auto body = [](const std::string& text) { return text.substr(text.find('\n')); };
  EXPECT_EQ(body(read_file(given)), body(read_file(plain)));
  EXPECT_NE(read_file(given).find("from " + file.string()), std::string::npos);
}

TEST(PrepareCli, RefusesABadPackingFile) {
  const fs::path file = prepared();
  const fs::path out = scratch("out");
  const std::string run = "run " + kSmall + " --out " + out.string() + " --set system.packing=";
  expect_refused(granrheo_cli(run + scratch("missing.bin").string()), "missing.bin", out);

  std::string bytes = read_file(file);
  bytes[bytes.size() / 2] ^= 1;
  const fs::path corrupt = scratch("corrupt.bin");
  std::ofstream(corrupt, std::ios::binary) << bytes;
  expect_refused(granrheo_cli(run + corrupt.string()), "checksum", out);

  const fs::path truncated = scratch("truncated.bin");
  std::ofstream(truncated, std::ios::binary) << read_file(file).substr(0, 1000);
  expect_refused(granrheo_cli(run + truncated.string()), "truncated", out);

  expect_refused(granrheo_cli(run + file.string() + " --set system.phi=0.68"), "system.phi = 0.68",
                 out);
  expect_refused(granrheo_cli(run + file.string() + " --set system.dimension=2"),
                 "a 3D packing, system.dimension = 2", out);
  expect_refused(granrheo_cli(run + file.string() + " --set 'system.diameters=[0.7,0.8,0.9,1.1]'"),
                 "species", out);
  expect_refused(granrheo_cli(run + file.string() + " --set ensemble.samples=2"),
                 "one packing file is one sample", out);
}

TEST(PrepareCli, PrepareRefusesBadInput) {
  const fs::path file = scratch("p.bin");
  const CliResult sample = granrheo_cli("prepare " + kSmall + " --sample 1 --out " + file.string());
  EXPECT_EQ(sample.exit_code, 2);
  EXPECT_NE(sample.stderr_text.find("--sample"), std::string::npos) << sample.stderr_text;
  const CliResult nowhere =
      granrheo_cli("prepare " + kSmall + " --out " + (scratch("no-dir") / "p.bin").string());
  EXPECT_EQ(nowhere.exit_code, 2);
  EXPECT_NE(nowhere.stderr_text.find("--out"), std::string::npos) << nowhere.stderr_text;
  EXPECT_EQ(granrheo_cli("prepare " + kSmall).exit_code, 2);  // --out is required
  EXPECT_FALSE(fs::exists(file));
}

TEST(PrepareCli, SampleKIsTheEnsemblesSampleK) {
  // --sample 1 of a two-sample ensemble of seed 0 is the packing of seed 1, the default's.
  const fs::path file = prepared("--set system.seed=0 --set ensemble.samples=2 --sample 1");
  const fs::path plain = scratch("plain");
  const fs::path given = scratch("given");
  ASSERT_EQ(granrheo_cli("run " + kSmall + " --out " + plain.string()).exit_code, 0);
  ASSERT_EQ(granrheo_cli("run " + kSmall + " --set system.packing=" + file.string() + " --out " +
                         given.string())
                .exit_code,
            0);
  EXPECT_EQ(read_file(given / "timeseries.csv"), read_file(plain / "timeseries.csv"));
}

}  // namespace
