// The sweep file: expansion (product, zip, lin and log ranges, samples), names, the points
// table and the one-line errors for bad files.
#include "sweep/sweep_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

namespace granrheo::sweep {
namespace {

Sweep parse(const std::string& text) { return parse_sweep(text, "test.toml", "out"); }

// The message of the ConfigError that parsing `text` throws; fails the test if none is thrown.
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const io::ConfigError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    return message;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

TEST(SweepFile, ProductOfAxesTimesSamplesLastAxisAndSamplesFastest) {
  const Sweep sweep = parse(R"(
[set]
"system.n" = 1000
[sweep]
"system.phi" = [0.66, 0.67]
"shear.gamma0" = [0.001, 0.01, 0.1]
samples = 2
)");
  ASSERT_EQ(sweep.axes.size(), 2u);
  // TOML tables are unordered: the axes come in the order of their keys.
  EXPECT_EQ(sweep.axes[0].key, "shear.gamma0");
  EXPECT_EQ(sweep.axes[1].key, "system.phi");
  ASSERT_EQ(sweep.points.size(), 12u);
  const Point& first = sweep.points[0];
  EXPECT_EQ(first.name, "gamma0=0.001_phi=0.66_seed=1");
  EXPECT_EQ(sweep.points[1].name, "gamma0=0.001_phi=0.66_seed=2");
  EXPECT_EQ(sweep.points[2].name, "gamma0=0.001_phi=0.67_seed=1");
  EXPECT_EQ(sweep.points[11].name, "gamma0=0.1_phi=0.67_seed=2");
  for (std::size_t i = 0; i < sweep.points.size(); ++i) {
    const Point& point = sweep.points[i];
    EXPECT_EQ(point.index, static_cast<int>(i));
    EXPECT_EQ(point.combination, static_cast<int>(i / 2));
    EXPECT_EQ(point.sample, static_cast<int>(i % 2));
    EXPECT_EQ(point.seed, 1u + i % 2);
    EXPECT_EQ(point.config.system.seed, point.seed);
    EXPECT_EQ(point.config.system.n, 1000);
    EXPECT_EQ(point.config.output.dir, "out/points/" + point.name);
    EXPECT_TRUE(point.invalid.empty()) << point.invalid;
  }
  EXPECT_DOUBLE_EQ(sweep.points[4].config.shear.gamma0, 0.01);
  EXPECT_DOUBLE_EQ(sweep.points[4].config.system.phi, 0.66);
  EXPECT_DOUBLE_EQ(sweep.points[7].config.system.phi, 0.67);
}

TEST(SweepFile, ZipPairsTheAxesValueByValue) {
  const Sweep sweep = parse(R"(
[sweep]
"shear.omega" = [0.1, 0.01]
"shear.cycles" = [2.0, 3.0]
combine = "zip"
)");
  ASSERT_EQ(sweep.points.size(), 2u);
  EXPECT_DOUBLE_EQ(sweep.points[0].config.shear.omega, 0.1);
  EXPECT_DOUBLE_EQ(sweep.points[0].config.shear.cycles, 2.0);
  EXPECT_DOUBLE_EQ(sweep.points[1].config.shear.omega, 0.01);
  EXPECT_DOUBLE_EQ(sweep.points[1].config.shear.cycles, 3.0);
  EXPECT_NE(error_of(R"(
[sweep]
"shear.omega" = [0.1, 0.01]
"shear.cycles" = [2.0]
combine = "zip"
)")
                .find("one length"),
            std::string::npos);
}

TEST(SweepFile, RangesHitTheirEndpointsExactly) {
  const Sweep sweep = parse(R"(
[sweep]
"shear.gamma0" = { log = [1e-4, 1.0, 9] }
"system.n" = { lin = [1000, 3000, 3] }
)");
  const Axis& gamma0 = sweep.axes[0];
  ASSERT_EQ(gamma0.key, "shear.gamma0");
  EXPECT_EQ(gamma0.spacing, Spacing::log);
  ASSERT_EQ(gamma0.numbers.size(), 9u);
  EXPECT_EQ(*gamma0.numbers.front(), 1e-4);
  EXPECT_EQ(*gamma0.numbers.back(), 1.0);
  // Log-spaced: a constant ratio 10^(4/8) between neighbours, to round-off.
  for (std::size_t i = 1; i < 9; ++i) {
    EXPECT_NEAR(*gamma0.numbers[i] / *gamma0.numbers[i - 1], std::sqrt(10.0), 1e-12);
  }
  const Axis& n = sweep.axes[1];
  EXPECT_EQ(n.spacing, Spacing::lin);
  // Integral range values are integer literals, which an integer key takes.
  EXPECT_EQ(n.values, (std::vector<std::string>{"1000", "2000", "3000"}));
  EXPECT_EQ(sweep.points.back().config.system.n, 3000);
  EXPECT_EQ(sweep.points.size(), 27u);
}

TEST(SweepFile, RangeValuesAreTheDecimalsMeant) {
  // (0.6 + 0.7) / 2 and 1e-3 * 1000^(1/3) in floating point are a rounding step off 0.65 and
  // 0.01; the sweep gives the decimals, as a run given them by hand would take.
  const Sweep sweep = parse(R"(
[sweep]
"system.phi" = { lin = [0.6, 0.7, 3] }
"shear.omega" = { log = [1e-3, 1.0, 4] }
)");
  EXPECT_EQ(*sweep.axes[1].numbers[1], 0.65);
  EXPECT_EQ(*sweep.axes[0].numbers[1], 0.01);
  EXPECT_EQ(*sweep.axes[0].numbers[2], 0.1);
  EXPECT_EQ(sweep.points[4].config.system.phi, 0.65);
  // The ends stay as given, to the last digit.
  const Sweep ends = parse("[sweep]\n\"system.phi\" = { lin = [0.6123456789012345, 0.7, 2] }\n");
  EXPECT_EQ(*ends.axes[0].numbers[0], 0.6123456789012345);
}

TEST(SweepFile, ZippedAxesMayRepeatAValue) {
  const Sweep sweep = parse(R"(
[sweep]
"shear.gamma0" = [0.01, 0.02]
"shear.omega" = [0.1, 0.1]
combine = "zip"
)");
  ASSERT_EQ(sweep.points.size(), 2u);
  EXPECT_EQ(sweep.points[0].name, "gamma0=0.01_omega=0.1_seed=1");
  EXPECT_EQ(sweep.points[1].name, "gamma0=0.02_omega=0.1_seed=1");
  EXPECT_NE(error_of(R"(
[sweep]
"shear.gamma0" = [0.01, 0.01]
"shear.omega" = [0.1, 0.1]
combine = "zip"
)")
                .find("share the directory name"),
            std::string::npos);
}

TEST(SweepFile, NamesKeepCloseValuesApart) {
  const Sweep sweep = parse(R"(
[sweep]
"system.phi" = [0.67001, 0.67002]
)");
  EXPECT_EQ(sweep.points[0].name, "phi=0.67001_seed=1");
  EXPECT_EQ(sweep.points[1].name, "phi=0.67002_seed=1");
  EXPECT_NE(error_of("[sweep]\n\"system.phi\" = [0.67, 0.67]\n").find("same directory"),
            std::string::npos);
  // One number written two ways is one value.
  EXPECT_NE(error_of("[sweep]\n\"shear.omega\" = [0.1, 1e-1]\n").find("twice"), std::string::npos);
}

TEST(SweepFile, StringAxesAndNoAxesAtAll) {
  const Sweep protocols = parse(R"(
[sweep]
"shear.protocol" = ["oscillatory", "steady"]
)");
  EXPECT_EQ(protocols.points[1].name, "protocol=steady_seed=1");
  // Tables show the string itself, not its TOML literal.
  EXPECT_NE(points_table(protocols).find(",steady,points/"), std::string::npos)
      << points_table(protocols);
  EXPECT_EQ(protocols.points[1].config.shear.protocol, "steady");
  const Sweep samples_only = parse("[sweep]\nsamples = 3\n");
  ASSERT_EQ(samples_only.points.size(), 3u);
  EXPECT_EQ(samples_only.points[2].name, "seed=3");
}

TEST(SweepFile, AValueTheConfigRefusesMakesThatPointInvalidOnly) {
  const Sweep sweep = parse("[sweep]\n\"system.phi\" = [0.67, 1.5]\n");
  EXPECT_TRUE(sweep.points[0].invalid.empty());
  EXPECT_NE(sweep.points[1].invalid.find("system.phi"), std::string::npos)
      << sweep.points[1].invalid;
}

TEST(SweepFile, BadFilesGetOneLineNamingTheKey) {
  EXPECT_NE(error_of("[sweep]\n\"shear.gamma\" = [1.0]\n").find("shear.gamma"), std::string::npos);
  EXPECT_NE(error_of("[sweep]\n\"shear.gamma0\" = []\n").find("no values"), std::string::npos);
  EXPECT_NE(error_of("[sweep]\n\"system.phi\" = [\"dense\"]\n").find("system.phi"),
            std::string::npos);
  EXPECT_NE(error_of("[sweep]\n\"system.phi\" = 0.67\n").find("system.phi"), std::string::npos);
  EXPECT_NE(error_of("[sweep]\n\"system.phi\" = { lin = [0.6, 0.7] }\n").find("lin"),
            std::string::npos);
  EXPECT_NE(error_of("[sweep]\n\"shear.omega\" = { log = [0.0, 1.0, 3] }\n").find("first > 0"),
            std::string::npos);
  EXPECT_NE(error_of("[sweep]\n\"output.dir\" = [\"a\", \"b\"]\n").find("--out"),
            std::string::npos);
  EXPECT_NE(error_of("[set]\n\"system.phi\" = 0.6\n[sweep]\n\"system.phi\" = [0.6]\n")
                .find("also in [set]"),
            std::string::npos);
  EXPECT_NE(error_of("[sweep]\nsamples = 0\n").find("samples"), std::string::npos);
  EXPECT_NE(error_of("[sweep]\ncombine = \"outer\"\n").find("combine"), std::string::npos);
  EXPECT_NE(error_of("axes = 3\n").find("unknown key 'axes'"), std::string::npos);
  EXPECT_NE(error_of("[set]\n\"system.q\" = 1\n").find("system.q"), std::string::npos);
  EXPECT_NE(error_of("base = \"/nonexistent/base.toml\"\n").find("/nonexistent/base.toml"),
            std::string::npos);
  EXPECT_NE(error_of("[sweep\n").find("test.toml"), std::string::npos);
  EXPECT_NE(error_of("[set]\n\"ensemble.samples\" = 2\n[sweep]\nsamples = 2\n").find("overlap"),
            std::string::npos);
  EXPECT_NE(error_of("[sweep]\n\"system.seed\" = [1, 2]\nsamples = 2\n").find("overlap"),
            std::string::npos);
}

TEST(SweepFile, TheTableAndDescriptionAreStableAndFollowTheFile) {
  const std::string text = R"(
[set]
"system.n" = 500
[sweep]
"shear.gamma0" = { log = [0.01, 1.0, 3] }
samples = 2
)";
  const Sweep a = parse(text);
  const Sweep b = parse(text);
  EXPECT_EQ(points_table(a), points_table(b));
  EXPECT_EQ(describe(a).dump(), describe(b).dump());
  EXPECT_EQ(points_table(a).substr(0, points_table(a).find('\n')),
            "index,name,sample,seed,shear.gamma0,dir");
  EXPECT_NE(points_table(a).find("\n1,gamma0=0.01_seed=2,1,2,0.01,points/gamma0=0.01_seed=2\n"),
            std::string::npos)
      << points_table(a);
  // The output directory is not part of the sweep; a changed [set] is another sweep.
  EXPECT_EQ(describe(parse_sweep(text, "test.toml", "elsewhere")).dump(), describe(a).dump());
  std::string changed = text;
  changed.replace(changed.find("500"), 3, "600");
  EXPECT_NE(describe(parse(changed)).dump(), describe(a).dump());
}

TEST(SweepFile, CsvFieldsAreQuotedOnlyWhenNeeded) {
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
}

}  // namespace
}  // namespace granrheo::sweep
