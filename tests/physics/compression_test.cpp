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
#include "protocol/compression.hpp"

#include <gtest/gtest.h>

#include <cmath>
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
struct Crystal {
  std::vector<Vec<D>> sites;
  Box<D> box;
};

Crystal<3> fcc(int cells) {
  const double a = kStartDistance * std::sqrt(2.0);
  const std::vector<Vec<3>> basis = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  Crystal<3> crystal;
  crystal.box = Box<3>::cube(cells * a);
  for (int i = 0; i < cells; ++i) {
    for (int j = 0; j < cells; ++j) {
      for (int k = 0; k < cells; ++k) {
        for (const auto& b : basis) {
          crystal.sites.push_back({a * (i + b[0]), a * (j + b[1]), a * (k + b[2])});
        }
      }
    }
  }
  return crystal;
}

Crystal<2> triangular(int per_row, int rows) {
  const double height = kStartDistance * std::sqrt(3.0) / 2.0;
  Crystal<2> crystal;
  crystal.box.length = {per_row * kStartDistance, rows * height};
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < per_row; ++i) {
      crystal.sites.push_back({kStartDistance * (i + 0.5 * (j % 2)), height * j});
    }
  }
  return crystal;
}

template <int D>
void expect_lattice_end_point(const Crystal<D>& crystal, const Lattice& lattice,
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
  expect_lattice_end_point<3>(fcc(4), kFcc, contact::spring_dashpot(1.0, 1.0), 1);
}

TEST(Compression, TriangularStopsAtTheLatticePressure) {
  expect_lattice_end_point<2>(triangular(8, 10), kTriangular, contact::spring_dashpot(1.0, 1.0), 1);
}

TEST(Compression, FrictionalFccStopsAtTheLatticePressure) {
  expect_lattice_end_point<3>(
      fcc(4), kFcc,
      contact::make_law("linear-friction",
                        {.k = 1.0, .eta = 1.0, .kt = 2.0 / 7.0, .eta_t = 0.5, .mu = 0.5}),
      2);
}

// Below the target the relaxed lattice would hold no pressure: a crystal that never reaches it
// (the target beyond the largest phi allowed) ends at the limit, not jammed.
TEST(Compression, StopsAtThePhiLimit) {
  const Crystal<3> crystal = fcc(4);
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
