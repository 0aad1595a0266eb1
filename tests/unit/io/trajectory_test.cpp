// Trajectory output: the extended XYZ writer (io/trajectory), the output.trajectory_every key,
// and the frame hook of the oscillatory driver and of the ensemble (protocol).
#include "io/trajectory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "protocol/duties.hpp"
#include "protocol/ensemble.hpp"
#include "protocol/preparation.hpp"
#include "protocol/run_driver.hpp"

namespace granrheo::io {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A frame owning its data (protocol::Frame only points at it).
struct OwnedFrame {
  protocol::Frame frame;
  std::vector<std::array<double, 3>> position;
  std::vector<double> radius;
  std::vector<std::uint32_t> id;

  OwnedFrame() = default;
  explicit OwnedFrame(const protocol::Frame& source)
      : frame(source),
        position(source.position.begin(), source.position.end()),
        radius(source.radius.begin(), source.radius.end()),
        id(source.id.begin(), source.id.end()) {
    point();
  }
  OwnedFrame(const OwnedFrame& other)
      : frame(other.frame), position(other.position), radius(other.radius), id(other.id) {
    point();
  }
  OwnedFrame& operator=(const OwnedFrame&) = delete;

  void point() {
    frame.position = position;
    frame.radius = radius;
    frame.id = id;
  }
};

OwnedFrame small_frame_2d() {
  OwnedFrame owned;
  owned.frame.step = 40;
  owned.frame.t = 8.0;
  owned.frame.gamma = 0.125;
  owned.frame.dimension = 2;
  owned.frame.box_length = {10.0, 8.0, 0.0};
  owned.frame.tilt = 0.25;
  owned.position = {{1.5, 0.5, 0.0}, {9.75, 7.25, 0.0}, {4.0, 3.0, 0.0}};
  owned.radius = {0.35, 0.5, 0.45};
  owned.id = {7, 2, 5};  // reordered grains: ids are written as they are, not as indices
  owned.point();
  return owned;
}

// Fractional coordinates of r in the sheared cell a = (L_x, 0, 0), b = (tilt L_y, L_y, 0),
// c = (0, 0, L_z).
std::array<double, 3> fractional(const protocol::Frame& frame, const std::array<double, 3>& r) {
  const auto& length = frame.box_length;
  const double fy = r[1] / length[1];
  const double fx = (r[0] - frame.tilt * r[1]) / length[0];
  const double fz = frame.dimension == 2 ? 0.0 : r[2] / length[2];
  return {fx, fy, fz};
}

// Overlapping pairs i < j, with minimum images taken in fractional coordinates of the cell
// (as scripts/snapshot.py does).
std::vector<std::pair<std::uint32_t, std::uint32_t>> overlapping_pairs(
    const protocol::Frame& frame) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  const std::size_t n = frame.position.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      std::array<double, 3> f = fractional(frame, frame.position[i]);
      const std::array<double, 3> g = fractional(frame, frame.position[j]);
      for (int d = 0; d < 3; ++d) f[d] -= g[d] + std::round(f[d] - g[d]);
      const double ly = frame.box_length[1];
      const double dx = f[0] * frame.box_length[0] + f[1] * frame.tilt * ly;
      const double dy = f[1] * ly;
      const double dz = frame.dimension == 2 ? 0.0 : f[2] * frame.box_length[2];
      const double contact = frame.radius[i] + frame.radius[j];
      if (dx * dx + dy * dy + dz * dz < contact * contact) {
        pairs.emplace_back(std::min(frame.id[i], frame.id[j]), std::max(frame.id[i], frame.id[j]));
      }
    }
  }
  return pairs;
}

// --- Writer -------------------------------------------------------------------------------------

TEST(Trajectory, FrameHasCountCommentAndOneLinePerGrain) {
  const OwnedFrame owned = small_frame_2d();
  const std::vector<std::string> lines = lines_of(format_frame(owned.frame));
  ASSERT_EQ(lines.size(), 3u + 2u);
  EXPECT_EQ(lines[0], "3");
  EXPECT_EQ(lines[1],
            "Lattice=\"10 0 0 2 8 0 0 0 1\" Properties=species:S:1:pos:R:3:radius:R:1:id:I:1 "
            "Time=8 Step=40 Strain=0.125 pbc=\"T T F\"");
  EXPECT_EQ(lines[2], "G 1.5 0.5 0 0.35 7");
  EXPECT_EQ(lines[3], "G 9.75 7.25 0 0.5 2");
  EXPECT_EQ(lines[4], "G 4 3 0 0.45 5");
}

TEST(Trajectory, LatticeIsTheShearedCell) {
  protocol::Frame frame;
  frame.dimension = 3;
  frame.box_length = {12.0, 10.0, 8.0};
  frame.tilt = -0.3;  // b = (tilt L_y, L_y, 0)
  EXPECT_EQ(lattice_string(frame), "12 0 0 -3 10 0 0 0 8");
  frame.tilt = -0.0;  // no "-0" for an unsheared cell
  EXPECT_EQ(lattice_string(frame), "12 0 0 0 10 0 0 0 8");
  EXPECT_NE(format_frame(frame).find("pbc=\"T T T\""), std::string::npos);
  frame.dimension = 2;
  frame.box_length = {12.0, 10.0, 0.0};
  frame.tilt = 1.0 / 3.0;  // 10 significant digits
  EXPECT_EQ(lattice_string(frame), "12 0 0 3.333333333 10 0 0 0 1");
}

TEST(Trajectory, WriterFlushesEveryFrame) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("granrheo_trajectory_" +
                     std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ".xyz");
  const OwnedFrame owned = small_frame_2d();
  const std::string one = format_frame(owned.frame);
  {
    TrajectoryWriter writer(path.string());
    writer.write(owned.frame);
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_EQ(text.str(), one) << "the frame is on disk before the writer closes";
    writer.write(owned.frame);
  }
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), one + one);
  std::filesystem::remove(path);
  EXPECT_THROW(TrajectoryWriter("/nonexistent-dir/trajectory.xyz"), std::runtime_error);
}

// --- Config -------------------------------------------------------------------------------------

TEST(Trajectory, ConfigKey) {
  EXPECT_EQ(Config{}.output.trajectory_every, 0);
  const Config c = parse_config("[output]\ntrajectory_every = 25\n", "t.toml");
  EXPECT_EQ(c.output.trajectory_every, 25);
  EXPECT_NE(to_toml(Config{}).find("trajectory_every = 0\n"), std::string::npos);
  EXPECT_EQ(parse_config(to_toml(c), "rt.toml").output.trajectory_every, 25);
  Config o;
  apply_override(o, "output.trajectory_every=3");
  EXPECT_EQ(o.output.trajectory_every, 3);
  try {
    parse_config("[output]\ntrajectory_every = -1\n", "t.toml");
    FAIL() << "negative trajectory_every accepted";
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("output.trajectory_every"), std::string::npos)
        << error.what();
  }
  EXPECT_THROW(parse_config("[output]\ntrajectory_every = 1.5\n", "t.toml"), ConfigError);
}

// --- Frame hook ---------------------------------------------------------------------------------

protocol::PackingSpec tiny_spec() {
  protocol::PackingSpec spec;
  spec.diameters = {0.7, 0.8, 0.9, 1.0};
  spec.counts = {50, 50, 50, 50};
  spec.phi = 0.87;
  spec.seed = 3;
  return spec;
}

// 20 steps of a fast oscillation (strain 0.10 and tilt * L_y ~ 1.2 by step 15), so that the
// sheared cell is visibly tilted and grains cross its faces.
protocol::ShearRun twenty_steps() {
  protocol::ShearRun run;
  run.dt = 0.2;
  run.strain = StrainProtocol::oscillatory(0.6, 0.2, 20 * run.dt / (2.0 * std::numbers::pi / 0.2));
  run.output_every = 5;
  run.trajectory_every = 5;
  return run;
}

// The duties of a run that records its rows and frames.
protocol::RunDuties<2> recording(const protocol::ShearRun& run,
                                 std::function<void(const protocol::OutputRow&)> rows,
                                 std::function<void(const protocol::Frame&)> frames) {
  protocol::RunDuties<2> duties;
  if (run.trajectory_every > 0) {
    duties.push_back(
        std::make_unique<protocol::Frames<2>>(run.trajectory_every, std::move(frames)));
  }
  duties.push_back(std::make_unique<protocol::RowSink<2>>(std::move(rows)));
  return duties;
}

TEST(TrajectoryHook, RunCallsItEveryFewSteps) {
  const protocol::PackingSpec spec = tiny_spec();
  const protocol::ShearRun run = twenty_steps();
  ASSERT_EQ(protocol::total_steps(run), 20);
  std::vector<OwnedFrame> frames;
  std::map<Step, protocol::OutputRow> rows;
  protocol::run_shear<2>(protocol::prepare_packing<2>(spec), run,
                         recording(
                             run, [&](const protocol::OutputRow& row) { rows[row.step] = row; },
                             [&](const protocol::Frame& frame) { frames.emplace_back(frame); }));
  ASSERT_EQ(frames.size(), 4u);
  const double side = protocol::packing_box_side(spec, 2);
  std::map<std::uint32_t, double> radius_of;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const protocol::Frame& frame = frames[f].frame;
    const Step step = static_cast<Step>(5 * f);
    EXPECT_EQ(frame.step, step);
    EXPECT_EQ(frame.t, time_at(step, run.dt));
    EXPECT_EQ(frame.gamma, run.strain.strain(frame.t));
    EXPECT_EQ(frame.dimension, 2);
    EXPECT_NEAR(frame.box_length[0], side, 1e-12);
    EXPECT_NEAR(frame.box_length[1], side, 1e-12);
    EXPECT_EQ(frame.box_length[2], 0.0);
    EXPECT_NEAR(frame.tilt, frame.gamma, 1e-15) << "strain below L_x / (2 L_y): tilt = gamma";
    ASSERT_EQ(frame.position.size(), 200u);
    ASSERT_EQ(frame.radius.size(), 200u);
    ASSERT_EQ(frame.id.size(), 200u);

    // Wrapped into the sheared cell, z = 0.
    for (const auto& r : frame.position) {
      const auto u = fractional(frame, r);
      EXPECT_GE(u[0], 0.0);
      EXPECT_LT(u[0], 1.0);
      EXPECT_GE(u[1], 0.0);
      EXPECT_LT(u[1], 1.0);
      EXPECT_EQ(r[2], 0.0);
    }
    // Every grain once, with its own radius in every frame.
    std::vector<std::uint32_t> ids(frame.id.begin(), frame.id.end());
    std::ranges::sort(ids);
    for (std::uint32_t k = 0; k < 200; ++k) ASSERT_EQ(ids[k], k);
    for (std::size_t i = 0; i < 200; ++i) {
      const auto [it, inserted] = radius_of.emplace(frame.id[i], frame.radius[i]);
      EXPECT_EQ(it->second, frame.radius[i]) << "grain " << frame.id[i];
    }
    // The cell and the positions together give the engine's contacts: the pairs that overlap
    // through the Lattice vectors' minimum images are the Z of the row at the same step.
    ASSERT_EQ(rows.count(step), 1u);
    const double contacts = 2.0 * static_cast<double>(overlapping_pairs(frame).size());
    EXPECT_NEAR(contacts / 200.0, rows[step].stress.contact_number, 1e-12) << "step " << step;

    // The written frame: N + 2 lines, the same ids.
    const std::vector<std::string> lines = lines_of(format_frame(frame));
    ASSERT_EQ(lines.size(), 202u);
    EXPECT_EQ(lines[0], "200");
    for (std::size_t i = 0; i < 200; ++i) {
      std::istringstream line(lines[i + 2]);
      std::string species;
      double x, y, z, radius;
      std::uint32_t id;
      line >> species >> x >> y >> z >> radius >> id;
      EXPECT_EQ(species, "G");
      EXPECT_EQ(id, frame.id[i]);
      EXPECT_NEAR(x, frame.position[i][0], 1e-8);
    }
  }
  EXPECT_GT(frames.back().frame.tilt * side, 1.0) << "the test should tilt the cell visibly";
}

TEST(TrajectoryHook, OffByDefault) {
  protocol::ShearRun run = twenty_steps();
  run.trajectory_every = 0;
  int calls = 0;
  protocol::run_shear<2>(
      protocol::prepare_packing<2>(tiny_spec()), run,
      recording(
          run, [](const protocol::OutputRow&) {}, [&](const protocol::Frame&) { ++calls; }));
  EXPECT_EQ(calls, 0);
}

// Every sample gets its frames, tagged with its index (calls may come from several threads).
TEST(TrajectoryHook, EnsembleTagsFramesBySample) {
  protocol::ShearRun run = twenty_steps();
  run.trajectory_every = 10;
  std::array<std::vector<Step>, 2> steps;
  protocol::SampleHooks<2> hooks;
  hooks.duties = [&](int sample) {
    protocol::RunDuties<2> duties;
    duties.push_back(std::make_unique<protocol::Frames<2>>(
        run.trajectory_every, [&steps, sample](const protocol::Frame& frame) {
          steps[static_cast<std::size_t>(sample)].push_back(frame.step);
        }));
    return duties;
  };
  const auto results = protocol::run_ensemble<2>(tiny_spec(), run, 2, hooks);
  ASSERT_EQ(results.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_TRUE(results[k].error.empty()) << results[k].error;
    EXPECT_EQ(steps[k], (std::vector<Step>{0, 10})) << "sample " << k;
  }
}

}  // namespace
}  // namespace granrheo::io
