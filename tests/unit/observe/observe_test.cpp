// Observables (src/observe): reduce_stress on hand-made parts, the sign convention through the
// force loop, and the rattler cascade of analyse_contacts on hand-built clusters.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <vector>

#include "../../physics/support.hpp"
#include "contact/laws.hpp"
#include "observe/contacts.hpp"
#include "observe/stress.hpp"

namespace granrheo {
namespace {

// S_x = -(sum of the x parts) / V for the three parts, S their sum,
// P = (sum virial + sum m|v|^2) / (d V), E_kin = sum m|v|^2 / 2, Z = 2 (contacts) / n (each
// contact belongs to two grains), max overlap ratio = the largest. The values are chosen by
// hand; all results are a few roundings from the exact decimal, hence 1e-15 relative.
TEST(ReduceStress, SumsThePartsWithTheDocumentedSigns) {
  StepObservables g;
  g.contact_parts.resize(3);
  const std::array<double, 3> elastic_xy = {0.1, -0.3, 0.05};      // sum -0.15
  const std::array<double, 3> dissipative_xy = {0.02, 0.01, 0.0};  // sum 0.03
  const std::array<double, 3> virial = {0.5, 0.25, 0.25};          // sum 1.0
  const std::array<double, 3> energy = {0.01, 0.02, 0.03};
  const std::array<double, 3> dissipation = {0.004, 0.0, 0.002};  // sum 0.006
  const std::array<std::uint64_t, 3> contacts = {3, 4, 5};        // 12 pairs
  const std::array<double, 3> overlap_ratio = {0.01, 0.07, 0.03};
  for (std::size_t k = 0; k < 3; ++k) {
    g.contact_parts[k] = {elastic_xy[k],  dissipative_xy[k], virial[k],  energy[k],
                          dissipation[k], overlap_ratio[k],  contacts[k]};
  }
  g.kinetic_parts = {{-0.004, 0.1}, {0.001, 0.2}, {0.0, 0.3}};  // sums -0.003 and 0.6
  const double volume = 8.0;
  const std::size_t grains = 6;
  const StressSample s = reduce_stress<2>(g, grains, volume);
  EXPECT_NEAR(s.shear_stress_elastic, 0.15 / 8.0, 1e-15);
  EXPECT_NEAR(s.shear_stress_dissipative, -0.03 / 8.0, 1e-15);
  EXPECT_NEAR(s.shear_stress_kinetic, 0.003 / 8.0, 1e-15);
  EXPECT_NEAR(s.shear_stress, (0.15 - 0.03 + 0.003) / 8.0, 1e-15);
  EXPECT_NEAR(s.pressure, (1.0 + 0.6) / (2.0 * 8.0), 1e-15);
  EXPECT_NEAR(s.kinetic_energy, 0.3, 1e-15);
  EXPECT_NEAR(s.elastic_energy, 0.06, 1e-15);
  EXPECT_NEAR(s.dissipation_rate, 0.006, 1e-15);  // a sum over the box, not divided by V
  EXPECT_DOUBLE_EQ(s.contact_number, 4.0);        // 2 * 12 / 6
  EXPECT_DOUBLE_EQ(s.max_overlap_ratio, 0.07);
  // the 3D pressure divides by 3 instead of 2
  EXPECT_NEAR(reduce_stress<3>(g, grains, volume).pressure, 1.6 / 24.0, 1e-15);
  // no grains: zeros, no division by zero
  const StressSample empty = reduce_stress<2>(StepObservables{}, 0, volume);
  EXPECT_EQ(empty.contact_number, 0.0);
  EXPECT_EQ(empty.shear_stress, 0.0);
}

// Sign convention through the force loop: under positive shear the compression axis is
// (1, -1), so a compressed contact with r_x r_y < 0 must give S_el > 0 (the documented
// "S > 0 for gamma > 0 in the elastic regime") and P > 0 (repulsion). For r = (-0.6, 0.6),
// |r| = 0.6 sqrt 2, unit diameters, k = 1: f_el = 1 - |r|, and the pair counts once:
//   S_el = -r_x f_el r_y / (|r| V) = 0.36 f_el / (|r| V),  P = f_el |r| / (2 V).
TEST(ReduceStress, CompressedContactAlongTheCompressionAxisGivesPositiveStress) {
  const double side = 6.0;
  auto particles = testing::grains_at<2>({{3.0, 3.0}, {3.6, 2.4}}, {0.5, 0.5});
  const auto state = testing::observe_static<2>(
      particles, LeesEdwards<2>::periodic(Box<2>::cube(side)), contact::spring_dashpot(1.0, 1.0));
  const double distance = 0.6 * std::sqrt(2.0);
  const double f = 1.0 - distance;
  const double volume = side * side;
  EXPECT_GT(state.stress.shear_stress_elastic, 0.0);
  EXPECT_GT(state.stress.pressure, 0.0);
  EXPECT_NEAR(state.stress.shear_stress_elastic, 0.36 * f / (distance * volume), 1e-15);
  EXPECT_NEAR(state.stress.pressure, f * distance / (2.0 * volume), 1e-15);
  EXPECT_NEAR(state.stress.elastic_energy, 0.5 * f * f, 1e-15);
  EXPECT_DOUBLE_EQ(state.stress.contact_number, 1.0);  // 2 contact ends / 2 grains
}

// 2D cascade (a rattler has fewer than d + 1 = 3 contacts). Unit diameters, contacts at
// distance 0.95:
//   C at the origin, O_1..O_6 on a hexagon of radius 0.95 (each O touches C and its two
//   neighbours: 3 contacts; C has 6; O_k and O_k+2 are 1.65 apart),
//   A in the notch outside O_1 (0 deg) and O_2 (60 deg), 0.95 from both (1.65 from C, 1.9 from
//   O_3 and O_6), and R 0.95 further out along A's direction (1.84 from O_1, O_2).
// Contacts: R 1 (A), A 3 (O_1, O_2, R), O_1 and O_2 4 (C, two O, A), other O 3, C 6.
// R is a rattler; without it A has 2 and is one too; then O_1, O_2 have 3 and stay.
// Result: 2 rattlers, Z of the 7 others = (6 + 6 * 3) / 7 = 24 / 7.
// Without the cascade it would be 1 rattler and Z = (6 + 4 * 3 + 2 * 4 + 2) / 8 = 28 / 8.
TEST(AnalyseContacts, RattlerRemovalCascades2D) {
  const double a = 0.95;
  const double pi = std::acos(-1.0);
  std::vector<Vec<2>> positions{{0.0, 0.0}};
  for (int k = 0; k < 6; ++k)
    positions.push_back({a * std::cos(k * pi / 3), a * std::sin(k * pi / 3)});
  const Vec<2> notch{positions[1][0] + positions[2][0], positions[1][1] + positions[2][1]};
  const double notch_radius = norm<2>(notch);
  positions.push_back(notch);
  positions.push_back({notch[0] * (1.0 + a / notch_radius), notch[1] * (1.0 + a / notch_radius)});
  for (auto& r : positions) {  // into the middle of a large box
    r[0] += 6.0;
    r[1] += 6.0;
  }
  auto particles = testing::grains_at<2>(positions, std::vector<double>(positions.size(), 0.5));
  const auto state = testing::observe_static<2>(
      particles, LeesEdwards<2>::periodic(Box<2>::cube(12.0)), contact::spring_dashpot(1.0, 1.0));
  EXPECT_DOUBLE_EQ(state.stress.contact_number, 30.0 / 9.0);  // all 9 grains, 15 contacts
  EXPECT_EQ(state.network.rattlers, 2u);
  EXPECT_DOUBLE_EQ(state.network.contact_number_non_rattlers, 24.0 / 7.0);
}

// 3D (a rattler has fewer than 4 contacts): a centre grain touching four grains at the
// vertices of a regular tetrahedron of circumradius 0.95 (edge 0.95 sqrt(8/3) = 1.55: the
// vertices do not touch). Each vertex has 1 contact, so all four are rattlers; the centre then
// has none and is one too: 5 rattlers, Z of non-rattlers 0 (defined as 0 for none left).
// Without the cascade the centre would stay with Z = 4.
TEST(AnalyseContacts, RattlerRemovalCascades3D) {
  const double s = 0.95 / std::sqrt(3.0);
  std::vector<Vec<3>> positions{{0, 0, 0}, {s, s, s}, {s, -s, -s}, {-s, s, -s}, {-s, -s, s}};
  for (auto& r : positions) {
    for (double& x : r) x += 4.0;
  }
  auto particles = testing::grains_at<3>(positions, std::vector<double>(5, 0.5));
  const auto state = testing::observe_static<3>(
      particles, LeesEdwards<3>::periodic(Box<3>::cube(8.0)), contact::spring_dashpot(1.0, 1.0));
  EXPECT_DOUBLE_EQ(state.stress.contact_number, 8.0 / 5.0);
  EXPECT_EQ(state.network.rattlers, 5u);
  EXPECT_EQ(state.network.contact_number_non_rattlers, 0.0);
}

// A long cascade: a zigzag strip of 40 grains (two rows of a triangular lattice with bonds of
// 0.95, unit diameters; grain k touches k +- 1 and k +- 2, so grains 0 and 39 have 2
// contacts, 1 and 38 have 3, the others 4) peels from both ends one grain at a time: removing
// grains 0 .. k-1 leaves k with 2 (the left end's cascade needs the partners above of each
// removed grain, the right end's its partners below). All 40 are rattlers. Beside it, far
// away, the hexagon of the 2D cascade above without A and R: C with 6 contacts and the six O
// with 3 each, a stable core: Z of its 7 grains = (6 + 6 * 3) / 7.
TEST(AnalyseContacts, LongCascadePeelsTheWholeStrip) {
  const double a = 0.95;
  const double pi = std::acos(-1.0);
  std::vector<Vec<2>> positions;
  for (int k = 0; k < 40; ++k) {
    positions.push_back({2.0 + 0.5 * a * k, 2.0 + (k % 2) * a * std::sqrt(3.0) / 2.0});
  }
  positions.push_back({10.0, 12.0});
  for (int k = 0; k < 6; ++k) {
    positions.push_back({10.0 + a * std::cos(k * pi / 3), 12.0 + a * std::sin(k * pi / 3)});
  }
  auto particles = testing::grains_at<2>(positions, std::vector<double>(positions.size(), 0.5));
  const auto state = testing::observe_static<2>(
      particles, LeesEdwards<2>::periodic(Box<2>::cube(24.0)), contact::spring_dashpot(1.0, 1.0));
  EXPECT_EQ(state.network.rattlers, 40u);
  EXPECT_DOUBLE_EQ(state.network.contact_number_non_rattlers, 24.0 / 7.0);
}

// With friction two contacts hold a grain (stable_contacts): the same strip of 40, whose grains
// have 2 to 4 contacts, keeps every grain, Z = (2 * 2 + 2 * 3 + 36 * 4) / 40 = 154 / 40, where the
// frictionless rule (3 in 2D) peels all 40. A frictional law with mu = 0 holds no tangential
// load and keeps the frictionless rule.
TEST(AnalyseContacts, FrictionalGrainsNeedTwoContacts) {
  const double a = 0.95;
  std::vector<Vec<2>> positions;
  for (int k = 0; k < 40; ++k) {
    positions.push_back({2.0 + 0.5 * a * k, 2.0 + (k % 2) * a * std::sqrt(3.0) / 2.0});
  }
  auto particles = testing::grains_at<2>(positions, std::vector<double>(positions.size(), 0.5));
  const auto frictional = contact::make_law(
      "linear-friction", {.k = 1.0, .eta = 1.0, .kt = 2.0 / 7.0, .eta_t = 0.5, .mu = 0.5});
  const auto sliding_only = contact::make_law(
      "linear-friction", {.k = 1.0, .eta = 1.0, .kt = 2.0 / 7.0, .eta_t = 0.5, .mu = 0.0});
  const auto stable = [](const contact::AnyLaw& law) {
    return contact::with_law(law, [](const auto& chosen) { return stable_contacts<2>(chosen); });
  };
  EXPECT_EQ(stable(frictional), 2u);
  EXPECT_EQ(stable(sliding_only), 3u);
  EXPECT_EQ(stable_contacts<2>(contact::spring_dashpot(1.0, 1.0)), 3u);
  EXPECT_EQ(stable_contacts<3>(contact::spring_dashpot(1.0, 1.0)), 4u);

  const auto boundary = LeesEdwards<2>::periodic(Box<2>::cube(24.0));
  VerletList<2> list(1.0, 0.3);
  list.build(particles, boundary);
  const ContactNetwork held = analyse_contacts<2>(particles, list, stable(frictional));
  EXPECT_EQ(held.rattlers, 0u);
  EXPECT_DOUBLE_EQ(held.contact_number_non_rattlers, 154.0 / 40.0);
  const ContactNetwork peeled = analyse_contacts<2>(particles, list, stable(sliding_only));
  EXPECT_EQ(peeled.rattlers, 40u);
}

// The textbook definition as the oracle: with the contacts found by trying every pair (minimum
// image, |r_ij| < R_i + R_j), remove all grains with fewer than d + 1 contacts among the
// remaining ones, and repeat until none is removed.
template <int D>
ContactNetwork rattlers_by_rounds(const Particles<D>& particles, const LeesEdwards<D>& boundary) {
  const std::size_t n = particles.size();
  std::vector<std::vector<std::size_t>> partners(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      Vec<D> raw;
      for (int d = 0; d < D; ++d) raw[d] = particles.position[d][i] - particles.position[d][j];
      if (norm<D>(boundary.minimum_image(raw)) < particles.radius[i] + particles.radius[j]) {
        partners[i].push_back(j);
        partners[j].push_back(i);
      }
    }
  }
  std::vector<bool> removed(n, false);
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<std::size_t> round;
    for (std::size_t i = 0; i < n; ++i) {
      if (removed[i]) continue;
      std::size_t kept = 0;
      for (const std::size_t j : partners[i]) kept += removed[j] ? 0 : 1;
      if (kept < D + 1) round.push_back(i);
    }
    for (const std::size_t i : round) removed[i] = true;
    changed = !round.empty();
  }
  ContactNetwork network;
  std::size_t ends = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (removed[i]) {
      ++network.rattlers;
      continue;
    }
    for (const std::size_t j : partners[i]) ends += removed[j] ? 0 : 1;
  }
  const std::size_t kept = n - network.rattlers;
  network.contact_number_non_rattlers =
      kept == 0 ? 0.0 : static_cast<double>(ends) / static_cast<double>(kept);
  return network;
}

// The queue's peeling against the oracle on packings of the paper's mix: jammed (FIRE-relaxed,
// 2D phi = 0.85 and 3D 0.7: a few rattlers) and random (phi = 0.5: most grains rattlers, long
// cascades). Integer counts, so the results must be equal.
template <int D>
void expect_rattlers_match_rounds(double phi, bool relax) {
  auto spec = testing::paper_mix(D == 2 ? 400 : 350, phi, 3);
  spec.fire.force_tolerance = 1e-8;
  spec.fire.max_iterations = 100000;
  auto packing = relax ? protocol::prepare_packing<D>(spec) : protocol::random_packing<D>(spec);
  const auto boundary = LeesEdwards<D>::periodic(packing.box);
  VerletList<D> list(2.0 * packing.particles.max_radius(), 0.3);
  list.build(packing.particles, boundary);
  const ContactNetwork fast = analyse_contacts<D>(packing.particles, list);
  const ContactNetwork slow = rattlers_by_rounds<D>(packing.particles, boundary);
  std::cout << "[rattlers] D=" << D << " phi=" << phi << " rattlers=" << slow.rattlers
            << " Z_nr=" << slow.contact_number_non_rattlers << "\n";
  EXPECT_GT(slow.rattlers, 0u);
  EXPECT_LT(slow.rattlers, packing.particles.size());
  EXPECT_EQ(fast.rattlers, slow.rattlers);
  EXPECT_EQ(fast.contact_number_non_rattlers, slow.contact_number_non_rattlers);
}

TEST(AnalyseContacts, MatchesRoundsOnJammedPacking2D) {
  expect_rattlers_match_rounds<2>(0.85, true);
}
TEST(AnalyseContacts, MatchesRoundsOnJammedPacking3D) {
  expect_rattlers_match_rounds<3>(0.7, true);
}
TEST(AnalyseContacts, MatchesRoundsOnRandomPacking2D) {
  expect_rattlers_match_rounds<2>(0.5, false);
}
TEST(AnalyseContacts, MatchesRoundsOnRandomPacking3D) {
  expect_rattlers_match_rounds<3>(0.5, false);
}

}  // namespace
}  // namespace granrheo
