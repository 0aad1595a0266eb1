// `granrheo prepare` and `system.packing`, as a user runs them: a run from a prepared packing
// gives the same timeseries.csv and analysis.csv as a run that prepared in-process, and resumes
// from its checkpoint as any run; a run from a LAMMPS data file of export-lammps shears; a bad
// packing file (missing, corrupted, not fitting the config), or one with ensemble.samples > 1,
// is refused with one line naming system.packing, exit code 2 and nothing written.
// `granrheo compress` jams a small frictional packing, writes its table and summary, gives the
// same bits on 1 and 2 threads, and refuses bad options with one line, exit code 2 and nothing
// written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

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

const std::string kCompressBase =
    "compress --quiet --set system.dimension=2 --set system.n=300 --set "
    "contact.law=linear-friction";
const std::string kCompress = kCompressBase + " --start-phi 0.7 --rate 1e-3 --pressure 1e-3";

// The rows of a CSV file without its header, split into fields.
std::vector<std::vector<std::string>> csv_rows(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::size_t begin = 0;
    for (std::size_t comma; (comma = line.find(',', begin)) != std::string::npos;
         begin = comma + 1) {
      fields.push_back(line.substr(begin, comma - begin));
    }
    fields.push_back(line.substr(begin));
    rows.push_back(fields);
  }
  return rows;
}

TEST(CompressCli, JamsAFrictionalPackingAndWritesItsTable) {
  const fs::path out = scratch("compressed");
  const CliResult made = granrheo_cli(kCompress + " --out " + out.string());
  ASSERT_EQ(made.exit_code, 0) << made.stderr_text;
  const nlohmann::json summary = nlohmann::json::parse(read_file(out / "summary.json"));
  EXPECT_EQ(summary["outcome"], "jammed");
  EXPECT_GE(summary["relaxations"].get<int>(), 1);
  const nlohmann::json& final_state = summary["final"];
  EXPECT_GE(final_state["P"].get<double>(), 0.5e-3);
  EXPECT_LT(final_state["E_kin_per_grain"].get<double>(), 1e-14);
  EXPECT_GT(final_state["phi"].get<double>(), 0.7);
  EXPECT_NE(read_file(out / "config.toml").find("phi = 0.7\n"), std::string::npos);

  // Header, and phi rising by rate dt observe_every = 1e-3 * 0.2 * 50 between rows while
  // compressing, standing still while relaxing (a row's flag is the phase that led to it, decided
  // at the row before); the summary's state is the last row's.
  const std::string table = read_file(out / "compression.csv");
  EXPECT_EQ(table.substr(0, table.find('\n')),
            "step,t,phi,compressing,P,E_kin_per_grain,E_el_per_grain,Z,Z_nr,rattlers,sliding");
  const auto rows = csv_rows(out / "compression.csv");
  ASSERT_GE(rows.size(), 3u);
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double rise = std::stod(rows[k][2]) - std::stod(rows[k - 1][2]);
    EXPECT_NEAR(rise, rows[k][3] == "1" ? 1e-2 : 0.0, 1e-12) << "row " << k;
  }
  // The summary's final state is the table's last row, column for column.
  std::vector<std::string> names;
  std::istringstream header(table.substr(0, table.find('\n')));
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  ASSERT_EQ(final_state.size(), names.size());
  for (std::size_t c = 0; c < names.size(); ++c) {
    const std::string& name = names[c];
    ASSERT_TRUE(final_state.contains(name)) << name;
    EXPECT_EQ(std::stod(rows.back()[c]), final_state[name].get<double>()) << name;
  }

  // The same bits on one and two threads.
  const fs::path one = scratch("one-thread");
  const fs::path two = scratch("two-threads");
  ASSERT_EQ(granrheo_cli(kCompress + " --threads 1 --out " + one.string()).exit_code, 0);
  ASSERT_EQ(granrheo_cli(kCompress + " --threads 2 --out " + two.string()).exit_code, 0);
  EXPECT_EQ(read_file(one / "compression.csv"), table);
  EXPECT_EQ(read_file(two / "compression.csv"), table);

  // A second compression into the same directory needs --overwrite.
  const CliResult again = granrheo_cli(kCompress + " --out " + out.string());
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.stderr_text.find("--overwrite"), std::string::npos) << again.stderr_text;
  EXPECT_EQ(read_file(out / "compression.csv"), table);
}

TEST(CompressCli, RefusesBadOptions) {
  const fs::path out = scratch("refused");
  for (const auto& [option, name] : std::vector<std::pair<std::string, std::string>>{
           {"--rate 0", "--rate"},
           {"--drag -1", "--drag"},
           {"--pressure 0", "--pressure"},
           {"--start-phi 1.2", "--start-phi"},
           {"--max-phi 0.4", "--max-phi"},
           {"--max-steps 0", "--max-steps"},
           {"--set system.phi=0.6", "system.phi"},
           {"--set \"system.phi = 0.6\"", "system.phi"},
           {"--set system.n=20", "system.n"},
           {"--set ensemble.samples=2", "ensemble.samples"},
           {"--set contact.mu=-1", "contact.mu"}}) {
    const CliResult refused = granrheo_cli(kCompressBase + " " + option + " --out " + out.string());
    EXPECT_EQ(refused.exit_code, 2) << option;
    EXPECT_NE(refused.stderr_text.find(name), std::string::npos) << refused.stderr_text;
    EXPECT_EQ(refused.stderr_text.find('\n'), refused.stderr_text.size() - 1)
        << refused.stderr_text;
    EXPECT_FALSE(fs::exists(out)) << option;
  }
}

}  // namespace
