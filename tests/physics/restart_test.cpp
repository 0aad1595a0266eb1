// Exact continuation: a run interrupted at any step and resumed from its checkpoint produces
// the same rows, bit for bit, and ends in the same engine state as the uninterrupted run.
//
// The checkpoints go through the real encoder and reader (io/checkpoint.hpp) in memory. Three
// kinds of interruption are tried on small sheared packings (N = 500, 3D and 2D, two cycles of a
// short period, so that the run crosses a cycle boundary and rebuilds its list several times):
//  - a chain that stops and resumes at every step of the run, alternating 1 and 2 threads;
//  - single interruptions at the step before, at and after each of the first eight neighbor-list
//    rebuilds (three under the sanitizers, GRANRHEO_SANITIZED, which run some 5x slower), in the
//    middle of those lists' lives, and around the cycle boundary;
//  - one run stopped several times at irregular steps.
// The same for a frictional law (linear-friction), whose spins and contact history (kept across
// the rebuilds) the checkpoint carries too.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstring>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "io/checkpoint.hpp"
#include "io/timeseries.hpp"
#include "protocol/duties.hpp"
#include "protocol/preparation.hpp"
#include "protocol/run_driver.hpp"
#include "protocol/simulation.hpp"
#include "support.hpp"

namespace granrheo {
namespace {

// Raw bytes of every persistent engine field (the same visit_state the checkpoint uses).
struct StateDigest {
  std::vector<std::string> fields;
  template <class T>
  void operator()(std::string_view name, T& field) {
    std::string bytes(name);
    bytes += ':';
    if constexpr (requires { field.data(); }) {
      bytes.append(reinterpret_cast<const char*>(field.data()),
                   field.size() * sizeof(*field.data()));
    } else {
      bytes.append(reinterpret_cast<const char*>(&field), sizeof(field));
    }
    fields.push_back(std::move(bytes));
  }
};

template <int D>
std::vector<std::string> digest(protocol::Simulation<D>& simulation) {
  StateDigest archive;
  simulation.particles.visit_state(archive);
  simulation.list.visit_state(archive);
  if (simulation.particles.rotates()) {
    simulation.particles.visit_spins(archive);
    simulation.with_integrator([&](auto& integrator) { integrator.visit_state(archive); });
  }
  return archive.fields;
}

// The bits of a row: every number it holds, max_overlap_ratio included.
std::string row_bits(const protocol::OutputRow& row) {
  std::string bits = io::format_row(row, true);
  const double values[] = {row.t,
                           row.gamma,
                           row.gamma_dot,
                           row.stress.shear_stress,
                           row.stress.shear_stress_elastic,
                           row.stress.shear_stress_dissipative,
                           row.stress.shear_stress_kinetic,
                           row.stress.pressure,
                           row.stress.elastic_energy,
                           row.stress.kinetic_energy,
                           row.stress.contact_number,
                           row.stress.max_overlap_ratio,
                           row.network.contact_number_non_rattlers};
  bits.append(reinterpret_cast<const char*>(values), sizeof(values));
  return bits;
}

template <int D>
struct Outcome {
  std::vector<std::string> rows;
  std::vector<std::string> final_state;
  protocol::RunStats stats;
  std::vector<std::int64_t> builds_before_step;  // list builds at the start of each step
  int interruptions = 0;
};

constexpr std::uint64_t kConfigHash = 0x5eed;

template <int D>
class RestartTest {
 public:
  explicit RestartTest(StrainProtocol strain = StrainProtocol::oscillatory(0.5, 0.2, 2.0, 0.5),
                       contact::AnyLaw law = contact::spring_dashpot(1.0, 1.0)) {
    const double phi = D == 3 ? 0.67 : 0.87;
    // A loosely relaxed packing is enough: the test is about the bits, not the jamming.
    protocol::PackingSpec spec = testing::paper_mix(500, phi, 7);
    spec.fire.force_tolerance = 1e-4;
    spec.fire.max_iterations = 20000;
    packing_ = protocol::prepare_packing<D>(spec);
    run_.strain = std::move(strain);  // default: period 31.4, 157 steps of dt = 0.2
    run_.law = law;
    // The frictional check runs at every resume; a few steps of it touch the same state.
    run_.frictional_check_steps = 20;
    run_.output_every = 3;
  }

  Step steps() const { return protocol::total_steps(run_); }
  const protocol::ShearRun& run() const { return run_; }

  // Runs from step 0 to the end, stopping at each step of `stops` and resuming from the
  // encoded checkpoint in a freshly assembled simulation; `record_builds` saves at every step
  // to record the list's build count.
  Outcome<D> run_with_stops(const std::vector<Step>& stops, bool alternate_threads = false,
                            bool record_builds = false) {
    Outcome<D> outcome;
    std::optional<io::CheckpointImage> image;
    std::size_t next_stop = 0;
    int segment = 0;
    while (true) {
      std::string checkpoint;
      const Step stop_at = next_stop < stops.size() ? stops[next_stop] : -1;
      typename protocol::Checkpoints<D>::Save save = [&](protocol::Simulation<D>& simulation,
                                                         const protocol::RunState& state) {
        io::SampleCheckpoint sample;
        sample.run = state;
        sample.box_length.assign(simulation.boundary.box().length.begin(),
                                 simulation.boundary.box().length.end());
        checkpoint = io::encode_checkpoint<D>(kConfigHash, sample, simulation);
        if (state.step == steps()) outcome.final_state = digest(simulation);
      };
      protocol::Packing<D> packing = packing_;
      protocol::Restore<D> restore;
      if (image) {
        io::SampleCheckpoint first_pass;
        packing = io::checkpoint_packing<D>(*image, first_pass);
        restore = [&](protocol::Simulation<D>& simulation, protocol::RunState& state) {
          io::SampleCheckpoint sample;
          io::restore_checkpoint<D>(*image, simulation, sample);
          state = sample.run;
        };
      }
      protocol::ShearRun run = run_;
      if (record_builds) {
        run.checkpoint_every = 1;
        save = [&, record = save](protocol::Simulation<D>& simulation,
                                  const protocol::RunState& state) {
          outcome.builds_before_step.resize(static_cast<std::size_t>(state.step) + 1);
          outcome.builds_before_step[static_cast<std::size_t>(state.step)] =
              simulation.list.builds();
          record(simulation, state);
        };
      }
      omp_set_num_threads(alternate_threads && segment % 2 == 1 ? 2 : 1);
      // The duties of `granrheo run`, less its files: stop, checkpoints, the stability watch
      // (which must not change the bits), the guard and the rows.
      protocol::RunDuties<D> duties;
      duties.push_back(std::make_unique<protocol::StopRequest<D>>(nullptr, stop_at));
      duties.push_back(std::make_unique<protocol::Checkpoints<D>>(run.checkpoint_every, 0.0, save));
      duties.push_back(std::make_unique<protocol::StabilityWatch<D>>(4));
      duties.push_back(std::make_unique<protocol::BlowUpGuard<D>>());
      duties.push_back(std::make_unique<protocol::RowSink<D>>(
          [&](const protocol::OutputRow& row) { outcome.rows.push_back(row_bits(row)); }));
      outcome.stats = protocol::run_shear<D>(std::move(packing), run, duties, nullptr, restore);
      ++segment;
      if (!outcome.stats.interrupted) break;
      ++outcome.interruptions;
      ++next_stop;
      image = io::parse_checkpoint(checkpoint, "in-memory checkpoint");
    }
    omp_set_num_threads(1);
    return outcome;
  }

 private:
  protocol::Packing<D> packing_;
  protocol::ShearRun run_;
};

template <int D>
void expect_same(const Outcome<D>& reference, const Outcome<D>& resumed, const std::string& what) {
  ASSERT_EQ(reference.rows.size(), resumed.rows.size()) << what;
  for (std::size_t r = 0; r < reference.rows.size(); ++r) {
    ASSERT_EQ(reference.rows[r], resumed.rows[r]) << what << ": row " << r;
  }
  ASSERT_FALSE(reference.final_state.empty());
  EXPECT_EQ(reference.final_state, resumed.final_state) << what << ": final engine state";
  EXPECT_EQ(reference.stats.neighbor_builds, resumed.stats.neighbor_builds) << what;
}

template <int D>
void check_every_kind_of_interruption(const contact::AnyLaw& law = contact::spring_dashpot(1.0,
                                                                                           1.0)) {
  RestartTest<D> test(StrainProtocol::oscillatory(0.5, 0.2, 2.0, 0.5), law);
  const Step steps = test.steps();
  const Outcome<D> reference = test.run_with_stops({}, false, true);
  ASSERT_EQ(reference.interruptions, 0);
  ASSERT_EQ(reference.builds_before_step.size(), static_cast<std::size_t>(steps) + 1);

  // Steps at which a rebuild happens (inside step s the list is rebuilt); the first build is
  // the constructor's, before step 0, and no save records the count before step 1.
  std::vector<Step> rebuilds;
  for (Step s = 1; s < steps; ++s) {
    if (reference.builds_before_step[static_cast<std::size_t>(s) + 1] >
        reference.builds_before_step[static_cast<std::size_t>(s)]) {
      rebuilds.push_back(s);
    }
  }
  ASSERT_GE(rebuilds.size(), 3u) << "the run should rebuild its list several times";

  // 1. Stop and resume at every step, alternating 1 and 2 threads.
  std::vector<Step> every_step;
  for (Step s = 0; s < steps; ++s) every_step.push_back(s);
  const Outcome<D> chained = test.run_with_stops(every_step, true);
  EXPECT_EQ(chained.interruptions, steps);
  expect_same(reference, chained, "stopped at every step");

  // 2. Single interruptions around each rebuild, mid-life of a list, around the cycle boundary.
  std::set<Step> points;
#ifdef GRANRHEO_SANITIZED
  constexpr std::size_t kTriedRebuilds = 3;
#else
  constexpr std::size_t kTriedRebuilds = 8;
#endif
  const std::size_t tried_rebuilds = std::min<std::size_t>(rebuilds.size(), kTriedRebuilds);
  for (Step s : std::vector<Step>(rebuilds.begin(), rebuilds.begin() + tried_rebuilds)) {
    for (Step offset : {-1, 0, 1}) points.insert(std::clamp<Step>(s + offset, 0, steps - 1));
  }
  for (std::size_t b = 0; b + 1 < tried_rebuilds; ++b) {
    points.insert((rebuilds[b] + rebuilds[b + 1]) / 2);
  }
  const Step cycle_boundary =
      static_cast<Step>(test.run().strain.period() / test.run().dt);  // last step of cycle 0
  for (Step offset : {-1, 0, 1, 2}) points.insert(cycle_boundary + offset);
  int singles = 0;
  for (Step point : points) {
    const Outcome<D> single = test.run_with_stops({point});
    EXPECT_EQ(single.interruptions, 1);
    expect_same(reference, single, "stopped at step " + std::to_string(point));
    ++singles;
  }

  // 3. Several irregular interruptions in one run.
  const Outcome<D> several = test.run_with_stops({5, 6, 40, 41, 157, steps - 1}, true);
  EXPECT_EQ(several.interruptions, 6);
  expect_same(reference, several, "stopped six times");

  std::printf(
      "%dD: %lld steps, %zu rebuilds; interruptions tried: %lld chained (every step), "
      "%d single, 6 in one run\n",
      D, static_cast<long long>(steps), rebuilds.size(),
      static_cast<long long>(chained.interruptions), singles);
}

TEST(Restart, ResumedRunIsBitIdentical3D) { check_every_kind_of_interruption<3>(); }

TEST(Restart, FrictionalResumedRunIsBitIdentical3D) {
  check_every_kind_of_interruption<3>(
      contact::LinearFriction{contact::spring_dashpot(1.0, 1.0), {2.0 / 7.0, 0.5, 0.5}});
}

TEST(Restart, FrictionalResumedRunIsBitIdentical2D) {
  check_every_kind_of_interruption<2>(
      contact::LinearFriction{contact::spring_dashpot(1.0, 1.0), {2.0 / 7.0, 0.5, 0.5}});
}

TEST(Restart, HertzMindlinResumedRunIsBitIdentical3D) {
  check_every_kind_of_interruption<3>(
      contact::HertzMindlin{contact::hertz(1.0, 1.0), {2.0 / 7.0, 0.5, 0.5}});
}

// The other protocols: interruptions around the steps where the protocol changes its law (the
// end of a step strain's ramp, the start of a sweep's next point) and a few irregular ones.
template <int D>
void check_protocol(const StrainProtocol& strain, const std::string& name) {
  RestartTest<D> test(strain);
  const Step steps = test.steps();
  const Outcome<D> reference = test.run_with_stops({});
  ASSERT_EQ(reference.interruptions, 0) << name;
  std::set<Step> points{1, steps / 3, steps - 1};
  for (const StrainSegment& segment : strain.segments()) {
    const auto kink = static_cast<Step>(std::llround(segment.t_begin / test.run().dt));
    for (Step offset : {-1, 0, 1}) points.insert(std::clamp<Step>(kink + offset, 0, steps - 1));
  }
  for (Step point : points) {
    const Outcome<D> single = test.run_with_stops({point});
    EXPECT_EQ(single.interruptions, 1) << name;
    expect_same(reference, single, name + ": stopped at step " + std::to_string(point));
  }
  const Outcome<D> several = test.run_with_stops({2, 3, steps / 2, steps - 2}, true);
  EXPECT_EQ(several.interruptions, 4) << name;
  expect_same(reference, several, name + ": stopped four times");
}

TEST(Restart, EveryProtocolResumesBitIdentically3D) {
  check_protocol<3>(StrainProtocol::steady(2e-3, 0.5, 0.1), "steady");
  check_protocol<3>(StrainProtocol::relaxation(0.05, 10.0, 40.0), "relaxation");
  check_protocol<3>(StrainProtocol::sweep("amplitude-sweep", {0.05, 0.2}, {0.5, 0.5}, 2.0, 1.0),
                    "amplitude-sweep");
}

TEST(Restart, EveryProtocolResumesBitIdentically2D) {
  check_protocol<2>(StrainProtocol::steady(2e-3, 0.5, 0.1), "steady");
  check_protocol<2>(StrainProtocol::sweep("frequency-sweep", {0.1, 0.1}, {1.0, 0.5}, 1.0, 0.0),
                    "frequency-sweep");
}

TEST(Restart, ResumedRunIsBitIdentical2D) { check_every_kind_of_interruption<2>(); }

}  // namespace
}  // namespace granrheo
