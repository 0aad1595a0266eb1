// The compression protocol (protocol/compression.hpp) on crystals, where its end point follows
// from the lattice sums.
//
// Monodisperse grains (sigma = 1) start at rest on a lattice of nearest-neighbor distance
// r0 > 1, out of contact. At rest the compression is affine: every grain keeps its lattice
// site (scaled), the peculiar velocities stay zero, the dashpots see no relative normal
// velocity, and by symmetry the contact forces on every grain cancel. So the pressure is the
// lattice sum of crystal_test.cpp at the current distance r, with F = k (1 - r):
//   fcc (3D):         P = 2 n r F = 2 sqrt(2) k (1 - r) / r^2,  phi = pi / (3 sqrt(2) r^3)
//   triangular (2D):  P = 3/2 n r F = sqrt(3) k (1 - r) / r,     phi = pi / (2 sqrt(3) r^2)
// (n the number density). The protocol pauses at the first observation with P >= P_t, then
// finds the lattice already at rest (E_kin below the tolerance) and holding P >= P_t / 2: jammed,
// after one pause, at a packing fraction phi_stop with phi* <= phi_stop < phi* + rate dt m (m
// steps between observations), where P(phi*) = P_t. The observed P at phi_stop equals the
// lattice sum to round-off (1e-9 relative: positions of size L ~ 6 rescaled ~1e3 times), and
// every grain has the lattice's coordination (12, 6) with no rattler.
// The same holds for a frictional law: with no tangential motion the stretches stay zero, so
// the result is identical; this checks that the box change reaches the frictional path too.
//
// The neighbor list under compression: a pair listed as out of reach at 1.3 diameters (contact
// distance 1 plus the skin 0.3) comes into contact after a linear shrink to 1 / 1.3 = 0.77, so
// the list must be rebuilt for the compression alone, before any grain has moved. A loose simple
// cubic lattice is compressed through contact (a shrink to 0.76 and beyond), and at every step
// the contacts the engine found are counted against every pair tried in the minimum image.
// (Summing the shrink as strain increments, 1 - f per step, rebuilds only at a shrink to
// e^-0.3 = 0.74: this test then finds none of the contacts for the steps in between.)
#include "protocol/compression.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/units.hpp"
#include "protocol/simulation.hpp"
#include "support.hpp"

namespace granrheo {
namespace {

constexpr double kStartDistance = 1.01;
constexpr double kPi = 3.14159265358979323846;

struct Lattice {
  double (*pressure)(double r);
  double (*phi)(double r);
  double coordination;
};

constexpr Lattice kFcc{[](double r) { return 2.0 * std::sqrt(2.0) * (1.0 - r) / (r * r); },
                       [](double r) { return kPi / (3.0 * std::sqrt(2.0) * r * r * r); }, 12.0};
constexpr Lattice kTriangular{[](double r) { return std::sqrt(3.0) * (1.0 - r) / r; },
                              [](double r) { return kPi / (2.0 * std::sqrt(3.0) * r * r); }, 6.0};

// The distance where the lattice's pressure is `pressure` (bisection on 0.9 < r < 1).
double distance_at_pressure(const Lattice& lattice, double pressure) {
  double low = 0.9, high = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (low + high);
    (lattice.pressure(mid) > pressure ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

template <int D>
void expect_lattice_end_point(const testing::Crystal<D>& crystal, const Lattice& lattice,
                              const contact::AnyLaw& law, int corrections) {
  auto particles =
      testing::grains_at<D>(crystal.sites, std::vector<double>(crystal.sites.size(), 0.5));
  protocol::Simulation<D> simulation(std::move(particles), LeesEdwards<D>::periodic(crystal.box),
                                     law, 0.2, 0.3, corrections);
  protocol::CompressionOptions options;
  options.rate = 1e-4;
  options.target_pressure = 1e-3;
  options.observe_every = 10;
  std::vector<protocol::CompressionRow> rows;
  const protocol::CompressionResult result = protocol::compress_to_pressure<D>(
      simulation, lattice.phi(kStartDistance), options,
      [&](const protocol::CompressionRow& row) { rows.push_back(row); });

  ASSERT_EQ(result.outcome, protocol::CompressionOutcome::jammed);
  EXPECT_EQ(result.relaxations, 1);
  ASSERT_GE(rows.size(), 2u);
  // The pause is at the second last row, the jammed state (the same lattice) at the last.
  const protocol::CompressionRow& paused = rows[rows.size() - 2];
  EXPECT_TRUE(paused.compressing);
  EXPECT_FALSE(result.last.compressing);
  EXPECT_EQ(result.last.phi, paused.phi);

  const double phi_star = lattice.phi(distance_at_pressure(lattice, options.target_pressure));
  const double phi_per_row = options.rate * 0.2 * static_cast<double>(options.observe_every);
  EXPECT_GE(paused.phi, phi_star);
  EXPECT_LT(paused.phi, phi_star + phi_per_row * (1.0 + 1e-9));
  // The row before the pause was still below the target.
  EXPECT_LT(rows[rows.size() - 3].stress.pressure, options.target_pressure);

  // The lattice sum at the observed distance: phi = phi(r) solved for r.
  const double r =
      kStartDistance * std::pow(lattice.phi(kStartDistance) / result.last.phi, 1.0 / D);
  EXPECT_NEAR(result.last.stress.pressure, lattice.pressure(r), 1e-9 * lattice.pressure(r));
  EXPECT_LT(result.last.stress.kinetic_energy, 1e-20);
  EXPECT_DOUBLE_EQ(result.last.stress.contact_number, lattice.coordination);
  EXPECT_EQ(result.last.network.rattlers, 0u);
  EXPECT_DOUBLE_EQ(result.last.network.contact_number_non_rattlers, lattice.coordination);
  // The box holds the grains at the recorded phi.
  const double grains_volume = static_cast<double>(crystal.sites.size()) * grain_volume<D>(1.0);
  EXPECT_NEAR(grains_volume / simulation.boundary.box().volume(), result.last.phi,
              1e-12 * result.last.phi);
}

TEST(Compression, FccStopsAtTheLatticePressure) {
  expect_lattice_end_point<3>(testing::fcc(4, kStartDistance), kFcc,
                              contact::spring_dashpot(1.0, 1.0), 1);
}

TEST(Compression, TriangularStopsAtTheLatticePressure) {
  expect_lattice_end_point<2>(testing::triangular(8, 10, kStartDistance), kTriangular,
                              contact::spring_dashpot(1.0, 1.0), 1);
}

TEST(Compression, FrictionalFccStopsAtTheLatticePressure) {
  expect_lattice_end_point<3>(
      testing::fcc(4, kStartDistance), kFcc,
      contact::make_law("linear-friction",
                        {.k = 1.0, .eta = 1.0, .kt = 2.0 / 7.0, .eta_t = 0.5, .mu = 0.5}),
      2);
}

// Pairs closer than `distance` in the periodic box (minimum image), by trying every pair.
std::int64_t pairs_within(const std::vector<Vec<3>>& positions, const Box<3>& box,
                          double distance) {
  std::int64_t pairs = 0;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    for (std::size_t j = i + 1; j < positions.size(); ++j) {
      double squared = 0.0;
      for (int d = 0; d < 3; ++d) {
        double r = positions[i][d] - positions[j][d];
        r -= box.length[d] * std::round(r / box.length[d]);
        squared += r * r;
      }
      if (squared < distance * distance) ++pairs;
    }
  }
  return pairs;
}

TEST(Compression, FindsEveryContactWhileTheBoxShrinksBeyondTheSkin) {
  // A simple cubic lattice of spacing 1.32, each site moved by up to 0.01 (a fixed sequence):
  // no pair is within 1.3 of another, so every contact forms in the first list's life, at a
  // shrink near 1 / 1.32 = 0.76, before which no force acts and no grain moves.
  constexpr int kCells = 8;
  constexpr double kSpacing = 1.32;
  std::vector<Vec<3>> sites;
  std::uint64_t state = 12345;
  const auto jitter = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return 0.01 * (static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5) * 2.0;
  };
  for (int i = 0; i < kCells; ++i) {
    for (int j = 0; j < kCells; ++j) {
      for (int k = 0; k < kCells; ++k) {
        sites.push_back(
            {kSpacing * i + jitter(), kSpacing * j + jitter(), kSpacing * k + jitter()});
      }
    }
  }
  const std::size_t grains = sites.size();
  auto particles = testing::grains_at<3>(sites, std::vector<double>(grains, 0.5));
  const Box<3> start_box = Box<3>::cube(kCells * kSpacing);
  const double start_phi = static_cast<double>(grains) * grain_volume<3>(1.0) / start_box.volume();
  protocol::Simulation<3> simulation(std::move(particles), LeesEdwards<3>::periodic(start_box),
                                     contact::spring_dashpot(1.0, 1.0), 0.2, 0.3, 1);
  protocol::CompressionOptions options;
  options.rate = 1e-2;
  options.drag = 1.0;
  options.observe_every = 1;
  options.target_pressure = 1e9;  // never reached
  options.max_phi = 0.6;          // past contact at 0.52 (pi / 6)
  std::vector<Vec<3>> previous;
  Box<3> previous_box;
  double previous_phi = 0.0;
  std::int64_t most_pairs = 0;
  int compared = 0;
  const auto snapshot = [&](double phi) {
    const Particles<3>& grains = simulation.particles;
    previous.assign(grains.size(), Vec<3>{});
    for (std::size_t i = 0; i < grains.size(); ++i) {
      for (int d = 0; d < 3; ++d) previous[i][d] = grains.position[d][i];
    }
    previous_box = simulation.boundary.box();
    previous_phi = phi;
  };
  const protocol::CompressionResult result = protocol::compress_to_pressure<3>(
      simulation, start_phi, options, [&](const protocol::CompressionRow& row) {
        if (!previous.empty()) {
          // The positions this row's step saw: the last snapshot (after its step), scaled by the
          // compression that followed it.
          const double factor = std::pow(previous_phi / row.phi, 1.0 / 3.0);
          for (auto& r : previous) {
            for (double& x : r) x *= factor;
          }
          for (double& length : previous_box.length) length *= factor;
          const auto found = static_cast<std::int64_t>(
              std::llround(row.stress.contact_number * static_cast<double>(grains) / 2.0));
          EXPECT_GE(found, pairs_within(previous, previous_box, 1.0 - 1e-9)) << "step " << row.step;
          EXPECT_LE(found, pairs_within(previous, previous_box, 1.0 + 1e-9)) << "step " << row.step;
          most_pairs = std::max(most_pairs, found);
          ++compared;
        }
        snapshot(row.phi);
      });
  EXPECT_EQ(result.outcome, protocol::CompressionOutcome::phi_limit);
  EXPECT_GT(compared, 150);
  EXPECT_GT(most_pairs, static_cast<std::int64_t>(grains));  // the lattice is in contact
  EXPECT_GT(simulation.list.builds(), 1);
}

// Below the target the relaxed lattice would hold no pressure: a crystal that never reaches it
// (the target beyond the largest phi allowed) ends at the limit, not jammed.
TEST(Compression, StopsAtThePhiLimit) {
  const testing::Crystal<3> crystal = testing::fcc(4, kStartDistance);
  auto particles =
      testing::grains_at<3>(crystal.sites, std::vector<double>(crystal.sites.size(), 0.5));
  protocol::Simulation<3> simulation(std::move(particles), LeesEdwards<3>::periodic(crystal.box),
                                     contact::spring_dashpot(1.0, 1.0), 0.2, 0.3, 1);
  protocol::CompressionOptions options;
  options.rate = 1e-3;
  options.target_pressure = 1.0;
  options.max_phi = 0.75;
  const protocol::CompressionResult result = protocol::compress_to_pressure<3>(
      simulation, kFcc.phi(kStartDistance), options, [](const protocol::CompressionRow&) {});
  EXPECT_EQ(result.outcome, protocol::CompressionOutcome::phi_limit);
  EXPECT_GT(result.last.phi, 0.75 - options.rate * 0.2 * 50);
}

}  // namespace
}  // namespace granrheo
