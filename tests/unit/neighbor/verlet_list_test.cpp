// VerletList (neighbor/verlet_list.hpp): contents against a brute force over minimum images,
// image table, rebuild criterion, input checks and the reordering done by build.
//
// Brute force: after build, the list must hold exactly the ordered pairs (i, j), i != j, with
// |minimum_image(r_i - r_j)| < R_i + R_j + skin, each once. A pair within 1e-12 of its cutoff
// could go either way by round-off and is left out of the equality (none occur in practice;
// the test counts them). Separations are compared with 1e-12 * L (positions ~L ~ 10).
#include "neighbor/verlet_list.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "../../physics/support.hpp"
#include "protocol/preparation.hpp"
#include "space/lees_edwards.hpp"

namespace granrheo {
namespace {

constexpr double kSkin = 0.3;

template <int D>
LeesEdwards<D> at_strain(const Box<D>& box, double gamma) {
  return LeesEdwards<D>(
      box, [gamma](double) { return gamma; }, [](double) { return 0.0; });
}

template <int D>
Vec<D> raw_difference(const Particles<D>& p, std::size_t i, std::size_t j) {
  Vec<D> r;
  for (int d = 0; d < D; ++d) r[d] = p.position[d][i] - p.position[d][j];
  return r;
}

// Image code layout documented by the shift table: code = (a + 1) + 3 (b + 1) + 9 (c + 1) for
// the image a L_x e_x + b (L_y e_y + offset e_x) + c L_z e_z.
std::array<int, 3> decode(int code) { return {code % 3 - 1, (code / 3) % 3 - 1, code / 9 - 1}; }

template <int D>
void expect_list_equals_brute_force(Particles<D> particles, const Box<D>& box, double gamma) {
  const auto boundary = at_strain<D>(box, gamma);
  VerletList<D> list(2.0 * particles.max_radius(), kSkin);
  list.build(particles, boundary);
  const std::size_t n = particles.size();

  std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t entry = list.offsets()[i]; entry < list.offsets()[i + 1]; ++entry) {
      const std::uint32_t j = list.neighbors()[entry];
      EXPECT_GT(j, i);  // a half list: each pair once, in the row of its lower index
      EXPECT_TRUE(listed.insert({static_cast<std::uint32_t>(i), j}).second) << "duplicate entry";
      // The stored image is the minimum image, and its code decodes to the shift used.
      const Vec<D> r = list.separation(particles, i, entry);
      const Vec<D> expected = boundary.minimum_image(raw_difference(particles, i, j));
      for (int d = 0; d < D; ++d) EXPECT_NEAR(r[d], expected[d], 1e-12 * box.length[d]);
      const auto image = decode(list.images()[entry]);
      if constexpr (D == 2) {
        EXPECT_EQ(image[2], 0);
      }
      for (int d = 0; d < D; ++d) {
        const double from_code = list.image_shifts()[d][list.images()[entry]];
        const double by_hand =
            d == 0 ? image[0] * box.length[0] + image[1] * boundary.tilt() * box.length[1]
                   : image[d] * box.length[d];
        EXPECT_NEAR(from_code, by_hand, 1e-12 * box.length[d]);
      }
    }
  }
  EXPECT_EQ(listed.size(), list.pair_entries());

  std::size_t expected_pairs = 0, borderline = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double distance = norm<D>(boundary.minimum_image(raw_difference(particles, i, j)));
      const double cutoff = particles.radius[i] + particles.radius[j] + kSkin;
      if (std::abs(distance - cutoff) < 1e-12) {
        ++borderline;
        continue;
      }
      const bool in_list =
          listed.count({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)}) != 0;
      if (distance < cutoff) {
        ++expected_pairs;
        EXPECT_TRUE(in_list) << "missing pair " << i << " " << j << " at " << distance
                             << " gamma=" << gamma;
      } else {
        EXPECT_FALSE(in_list) << "extra pair " << i << " " << j << " at " << distance;
      }
    }
  }
  EXPECT_EQ(borderline, 0u);
  EXPECT_GT(expected_pairs, n);  // the list is not trivially empty
}

// Random (unrelaxed) packings at phi = 0.7, so pairs exist across every face and corner.
template <int D>
void expect_complete_at_strains(std::int64_t grains) {
  const auto packing = protocol::random_packing<D>(testing::paper_mix(grains, 0.7, 21));
  for (double gamma : {0.0, 0.3, 0.7, 1.9, 5.5}) {
    expect_list_equals_brute_force<D>(packing.particles, packing.box, gamma);
  }
}

TEST(VerletList, HoldsExactlyThePairsWithinReach2D) { expect_complete_at_strains<2>(300); }
TEST(VerletList, HoldsExactlyThePairsWithinReach3D) { expect_complete_at_strains<3>(300); }

// The hardest case for the cell list: unit grains only (every pair reaches 1.3) at the largest
// tilt |tilt| = L_x / (2 L_y) (strain 0.5: the offset is exactly half a period), where a pair
// with |dx|, |dy| < 1.3 can be up to 1.3 (1 + 1/2) apart in the sheared coordinate s.
template <int D>
void expect_complete_at_largest_tilt(std::int64_t grains) {
  protocol::PackingSpec spec;
  spec.diameters = {1.0};
  spec.counts = {grains};
  spec.phi = 0.7;
  spec.seed = 31;
  const auto packing = protocol::random_packing<D>(spec);
  for (double gamma : {0.5, -0.5 + 1e-9}) {
    expect_list_equals_brute_force<D>(packing.particles, packing.box, gamma);
  }
}

TEST(VerletList, HoldsExactlyThePairsWithinReachAtLargestTilt2D) {
  expect_complete_at_largest_tilt<2>(800);
}
TEST(VerletList, HoldsExactlyThePairsWithinReachAtLargestTilt3D) {
  expect_complete_at_largest_tilt<3>(600);
}

// A box of only 2 cells along x (4.2 / 1.95) and 3 along y: the "fewer than three cells" path
// visits every cell once, so no pair is counted twice.
TEST(VerletList, HoldsExactlyThePairsWithinReachInATwoCellBox) {
  const Box<2> box = Box<2>::cube(4.2);
  std::mt19937_64 engine(3);
  std::vector<Vec<2>> positions;
  std::vector<double> radii;
  for (int i = 0; i < 14; ++i) {
    positions.push_back({4.2 * static_cast<double>(engine() >> 11) * 0x1.0p-53,
                         4.2 * static_cast<double>(engine() >> 11) * 0x1.0p-53});
    radii.push_back(0.5);
  }
  for (double gamma : {0.0, 0.3, 1.9}) {
    expect_list_equals_brute_force<2>(testing::grains_at<2>(positions, radii), box, gamma);
  }
}

// Between builds positions are not wrapped and the image table follows the strain
// continuously: after an affine shear from gamma_b = 0.45 to 0.62 (the tilt wraps from +0.45
// to -0.38 in a square box on the way), each entry's separation is the built one plus
// (gamma - gamma_b) r_y e_x, exactly what the deformation does to the pair.
template <int D>
void expect_image_table_follows_strain() {
  auto packing = protocol::random_packing<D>(testing::paper_mix(300, 0.7, 5));
  auto& p = packing.particles;
  constexpr double kBuild = 0.45, kLater = 0.62;
  LeesEdwards<D> boundary(
      packing.box, [](double t) { return t == 0.0 ? kBuild : kLater; }, [](double) { return 0.0; });
  VerletList<D> list(2.0 * p.max_radius(), kSkin);
  list.build(p, boundary);
  std::vector<Vec<D>> built(list.pair_entries());
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e) {
      built[e] = list.separation(p, i, e);
    }
  }
  for (std::size_t i = 0; i < p.size(); ++i)
    p.position[0][i] += (kLater - kBuild) * p.position[1][i];
  boundary.set_time(1.0);
  ASSERT_LT(boundary.tilt(), 0.0);  // the tilt wrapped
  list.update_images(boundary);
  const double l = packing.box.length[0];
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e) {
      const Vec<D> now = list.separation(p, i, e);
      Vec<D> expected = built[e];
      expected[0] += (kLater - kBuild) * built[e][1];
      for (int d = 0; d < D; ++d) EXPECT_NEAR(now[d], expected[d], 1e-12 * l);
      // and it is still the minimum image at the new strain (all pairs are short)
      const Vec<D> minimum = boundary.minimum_image(raw_difference(p, i, list.neighbors()[e]));
      for (int d = 0; d < D; ++d) EXPECT_NEAR(now[d], minimum[d], 1e-12 * l);
    }
  }
}

TEST(VerletList, ImageTableFollowsTheStrainBetweenBuilds2D) {
  expect_image_table_follows_strain<2>();
}
TEST(VerletList, ImageTableFollowsTheStrainBetweenBuilds3D) {
  expect_image_table_follows_strain<3>();
}

// needs_rebuild(): rebuild unless 2 u + Gamma (sigma_max + 2 u) < skin, with u the largest
// peculiar displacement at any time since the build (running maximum of set_max_displacement) and
// Gamma the traversed strain sum |dgamma| (record_strain_increment). Here sigma_max = 1 and skin =
// 0.3.
TEST(VerletList, NeedsRebuildFollowsTheDocumentedCriterion) {
  const auto packing = protocol::random_packing<2>(testing::paper_mix(100, 0.7, 1));
  auto particles = packing.particles;
  const auto boundary = LeesEdwards<2>::periodic(packing.box);
  VerletList<2> list(1.0, kSkin);
  list.build(particles, boundary);
  EXPECT_FALSE(list.needs_rebuild());
  EXPECT_EQ(list.builds(), 1);

  // displacement only: threshold u = skin / 2 = 0.15
  list.set_max_displacement(0.15 - 1e-9);
  EXPECT_FALSE(list.needs_rebuild());
  list.set_max_displacement(0.15 + 1e-9);
  EXPECT_TRUE(list.needs_rebuild());
  list.set_max_displacement(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(list.needs_rebuild());  // a blown-up state asks for a build (which then throws)

  // u is a running maximum since the build: a smaller value later does not lower it
  list.build(particles, boundary);
  list.set_max_displacement(0.2);
  list.set_max_displacement(0.0);
  EXPECT_TRUE(list.needs_rebuild());

  // strain only: threshold Gamma = skin / sigma_max = 0.3; increments count with their size
  list.build(particles, boundary);
  list.record_strain_increment(0.2);
  EXPECT_FALSE(list.needs_rebuild());
  list.record_strain_increment(-0.1 + 1e-9);  // |dgamma|: a reversal still traverses strain
  EXPECT_FALSE(list.needs_rebuild());         // Gamma = 0.3 - 1e-9
  list.record_strain_increment(2e-9);
  EXPECT_TRUE(list.needs_rebuild());

  // both: with u = 0.05, 0.1 + Gamma * 1.1 < 0.3 iff Gamma < 0.181818...
  list.build(particles, boundary);  // resets u and Gamma
  EXPECT_FALSE(list.needs_rebuild());
  EXPECT_EQ(list.builds(), 4);
  list.set_max_displacement(0.05);
  list.record_strain_increment(0.18);
  EXPECT_FALSE(list.needs_rebuild());  // 0.1 + 0.198 = 0.298
  list.record_strain_increment(0.0036);
  EXPECT_TRUE(list.needs_rebuild());  // 0.1 + 0.20196 = 0.30196
}

// The criterion keeps the list complete along a prescribed motion (no dynamics): every step
// the strain changes by dgamma along gamma = 1 - cos(2 pi k / 600) (0 -> 2 -> 0, |dgamma| <=
// 0.0105), the grains follow the affine flow x += dgamma y plus a random peculiar step uniform
// in [-b, b] per component, and the test reports both to the list as the integrator does
// (displacement_arrays, set_max_displacement, record_strain_increment), rebuilding when
// needs_rebuild() says so. After every step every overlapping pair (brute force over minimum
// images) must be in the list. Two motions: nearly affine (b = 0.003, the strain term decides
// the rebuilds) and strongly non-affine (b = 0.03, the displacement term decides). Sabotaged
// variants leave out the report that decides; then the list goes stale and overlapping pairs
// go missing, which shows the check can fail.
enum class Report { kBoth, kNoStrain, kNoDisplacement };

struct CriterionRun {
  std::int64_t builds = 0;
  std::int64_t missing = 0;  // overlapping pairs absent from the list, summed over steps
};

template <int D>
CriterionRun follow_prescribed_motion(double bound, Report report) {
  auto packing = protocol::random_packing<D>(testing::paper_mix(100, D == 2 ? 0.6 : 0.35, 8));
  auto& p = packing.particles;
  double gamma = 0.0;
  LeesEdwards<D> boundary(
      packing.box, [&gamma](double) { return gamma; }, [](double) { return 0.0; });
  VerletList<D> list(2.0 * p.max_radius(), kSkin);
  list.build(p, boundary);
  std::mt19937_64 engine(99);
  CriterionRun run;
  const double pi = std::acos(-1.0);
  for (int k = 0; k < 600; ++k) {
    const double next = 1.0 - std::cos(2.0 * pi * (k + 1) / 600.0);
    const double increment = next - gamma;
    auto& displacement = list.displacement_arrays();
    double max_squared = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.position[0][i] += increment * p.position[1][i];
      double squared = 0.0;
      for (int d = 0; d < D; ++d) {
        const double step = bound * (2.0 * static_cast<double>(engine() >> 11) * 0x1.0p-53 - 1.0);
        p.position[d][i] += step;
        displacement[d][i] += step;
        squared += displacement[d][i] * displacement[d][i];
      }
      max_squared = std::max(max_squared, squared);
    }
    if (report != Report::kNoDisplacement) list.set_max_displacement(std::sqrt(max_squared));
    if (report != Report::kNoStrain) list.record_strain_increment(increment);
    gamma = next;
    boundary.set_time(0.0);  // re-reads gamma
    if (list.needs_rebuild()) list.build(p, boundary);
    list.update_images(boundary);

    std::set<std::pair<std::size_t, std::size_t>> listed;
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (std::uint32_t e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e) {
        listed.insert({i, list.neighbors()[e]});
      }
    }
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const double distance = norm<D>(boundary.minimum_image(raw_difference(p, i, j)));
        if (distance < p.radius[i] + p.radius[j] && listed.count({i, j}) == 0) ++run.missing;
      }
    }
  }
  run.builds = list.builds();
  return run;
}

template <int D>
void expect_criterion_keeps_list_complete() {
  for (double bound : {0.003, 0.03}) {
    const CriterionRun honest = follow_prescribed_motion<D>(bound, Report::kBoth);
    EXPECT_EQ(honest.missing, 0) << bound;
    // Traversed strain 4 at <= 0.3 per list: at least 14 builds; the lists lived several steps.
    EXPECT_GE(honest.builds, 14) << bound;
    EXPECT_LT(honest.builds, 200) << bound;
  }
  const CriterionRun no_strain = follow_prescribed_motion<D>(0.003, Report::kNoStrain);
  const CriterionRun no_displacement = follow_prescribed_motion<D>(0.03, Report::kNoDisplacement);
  std::cout << "[criterion] D=" << D << " sabotaged: no strain builds=" << no_strain.builds
            << " missing=" << no_strain.missing
            << ", no displacement builds=" << no_displacement.builds
            << " missing=" << no_displacement.missing << "\n";
  EXPECT_GT(no_strain.missing, 0);
  EXPECT_GT(no_displacement.missing, 0);
}

TEST(VerletList, RebuildCriterionKeepsTheListComplete2D) {
  expect_criterion_keeps_list_complete<2>();
}
TEST(VerletList, RebuildCriterionKeepsTheListComplete3D) {
  expect_criterion_keeps_list_complete<3>();
}

// The cell list needs two cells of width w_x = (sigma_max + skin) (1 + L_x / (2 L_y)) along x
// and w = sigma_max + skin along the other axes: a square 2D box needs L >= 2 * 1.3 * 1.5 = 3.9.
TEST(VerletList, RejectsABoxTooSmallForTheCellList) {
  auto make = [](const Box<2>& box) {
    return testing::grains_at<2>({{0.5, 0.5}, {box.length[0] / 2, box.length[1] / 2}}, {0.5, 0.5});
  };
  VerletList<2> list(1.0, kSkin);
  for (double side : {3.8, 3.0}) {
    auto p = make(Box<2>::cube(side));
    EXPECT_THROW(list.build(p, LeesEdwards<2>::periodic(Box<2>::cube(side))), std::invalid_argument)
        << side;
  }
  auto fits = make(Box<2>::cube(4.0));
  EXPECT_NO_THROW(list.build(fits, LeesEdwards<2>::periodic(Box<2>::cube(4.0))));
  // Too short along y only (2.5 < 2 * 1.3; along x 10 > 2 * 1.3 * (1 + 10 / 5) = 7.8).
  Box<2> flat;
  flat.length = {10.0, 2.5};
  auto p = make(flat);
  EXPECT_THROW(list.build(p, LeesEdwards<2>::periodic(flat)), std::invalid_argument);
  // 3D: z too short
  Box<3> thin;
  thin.length = {8.0, 8.0, 2.5};
  auto q = testing::grains_at<3>({{1.0, 1.0, 1.0}, {4.0, 4.0, 1.0}}, {0.5, 0.5});
  VerletList<3> list3(1.0, kSkin);
  EXPECT_THROW(list3.build(q, LeesEdwards<3>::periodic(thin)), std::invalid_argument);
}

TEST(VerletList, RejectsNonFinitePositions) {
  const Box<3> box = Box<3>::cube(6.0);
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    for (int axis = 0; axis < 3; ++axis) {
      auto p = testing::grains_at<3>({{1.0, 1.0, 1.0}, {3.0, 3.0, 3.0}}, {0.5, 0.5});
      p.position[axis][1] = bad;
      VerletList<3> list(1.0, kSkin);
      EXPECT_THROW(list.build(p, LeesEdwards<3>::periodic(box)), std::runtime_error) << axis;
    }
  }
}

// build wraps the grains and sorts them by cell (cells numbered with x fastest, in sheared
// coordinates s = x - tilt y, cell width as above, floor(L / w) cells per axis); the arrays move
// together and the ids stay a permutation that names each grain's data.
template <int D>
void expect_sorted_by_cell(double gamma) {
  auto packing = protocol::random_packing<D>(testing::paper_mix(400, 0.7, 9));
  testing::randomize_velocities(packing.particles, 1.0, 4);
  auto& p = packing.particles;
  for (std::size_t i = 0; i < p.size(); ++i) p.acceleration[0][i] = static_cast<double>(i);
  const auto boundary = at_strain<D>(packing.box, gamma);
  Particles<D> original = p;
  boundary.wrap(original);  // where build must put each grain
  VerletList<D> list(2.0 * p.max_radius(), kSkin);
  list.build(p, boundary);

  std::vector<std::uint32_t> ids = p.id;
  std::sort(ids.begin(), ids.end());
  for (std::size_t k = 0; k < ids.size(); ++k) ASSERT_EQ(ids[k], k);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::uint32_t id = p.id[i];
    EXPECT_EQ(p.radius[i], original.radius[id]);
    EXPECT_EQ(p.acceleration[0][i], static_cast<double>(id));
    for (int d = 0; d < D; ++d) {
      EXPECT_EQ(p.position[d][i], original.position[d][id]);
      EXPECT_EQ(p.velocity[d][i], original.velocity[d][id]);
    }
  }

  const Box<D>& box = packing.box;
  std::array<int, D> cells;
  for (int d = 0; d < D; ++d) {
    const double reach = 2.0 * p.max_radius() + kSkin;
    const double width = d == 0 ? reach * (1.0 + 0.5 * box.length[0] / box.length[1]) : reach;
    cells[d] = std::max(1, static_cast<int>(std::floor(box.length[d] / width)));
  }
  auto cell_of = [&](std::size_t i) {
    long index = 0;
    for (int d = D - 1; d >= 0; --d) {
      double x = p.position[d][i];
      if (d == 0) x -= boundary.tilt() * p.position[1][i];
      const int c = std::clamp(static_cast<int>(x / box.length[d] * cells[d]), 0, cells[d] - 1);
      index = index * cells[d] + c;
    }
    return index;
  };
  std::size_t increases = 0;
  for (std::size_t i = 1; i < p.size(); ++i) {
    EXPECT_LE(cell_of(i - 1), cell_of(i)) << i;
    if (cell_of(i - 1) < cell_of(i)) ++increases;
  }
  EXPECT_GT(increases, 8u);  // many cells in use: the order is a real sort
}

TEST(VerletList, BuildSortsGrainsByCell2D) { expect_sorted_by_cell<2>(0.7); }
TEST(VerletList, BuildSortsGrainsByCell3D) { expect_sorted_by_cell<3>(1.9); }

// The task layout behind the deterministic parallel force sums (header of verlet_list.hpp):
// the tasks cover the rows in order, every task is in exactly one phase, and the grains a task
// touches (its rows and their neighbors) are disjoint from those of every other task of its
// phase (the condition for threads to add to grains without a race). A phase with a single
// task leaves a second thread idle, so the tasks per phase are checked too.
template <int D>
void expect_phases_touch_disjoint_grains(std::int64_t grains, std::size_t min_tasks_per_phase) {
  const auto packing = protocol::random_packing<D>(testing::paper_mix(grains, 0.7, 8));
  auto p = packing.particles;
  const auto boundary = at_strain<D>(packing.box, 0.7);
  VerletList<D> list(2.0 * p.max_radius(), kSkin);
  list.build(p, boundary);
  const auto& tasks = list.task_begin();
  const std::size_t task_count = tasks.size() - 1;
  ASSERT_GE(task_count, 4u);  // enough layers for the check to mean something
  EXPECT_EQ(tasks.front(), 0u);
  EXPECT_EQ(tasks.back(), p.size());
  for (std::size_t t = 0; t < task_count; ++t) ASSERT_LE(tasks[t], tasks[t + 1]);
  std::vector<int> seen(task_count, 0);
  // touched_by[g]: the last task of the current phase that touched grain g.
  std::vector<std::int64_t> touched_by(p.size(), -1);
  std::size_t pairs_checked = 0;
  for (const auto& phase : list.phases()) {
    EXPECT_GE(phase.size(), min_tasks_per_phase);
    std::fill(touched_by.begin(), touched_by.end(), -1);
    for (std::uint32_t t : phase) {
      ++seen[t];
      auto touch = [&](std::uint32_t grain) {
        EXPECT_TRUE(touched_by[grain] == -1 || touched_by[grain] == t)
            << "grain " << grain << " in tasks " << touched_by[grain] << " and " << t;
        touched_by[grain] = t;
      };
      for (std::uint32_t i = tasks[t]; i < tasks[t + 1]; ++i) {
        touch(i);
        for (std::uint32_t e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e) {
          touch(list.neighbors()[e]);
          ++pairs_checked;
        }
      }
    }
  }
  for (int count : seen) EXPECT_EQ(count, 1);
  EXPECT_EQ(pairs_checked, list.pair_entries());
}

TEST(VerletList, PhasesTouchDisjointGrains2D) { expect_phases_touch_disjoint_grains<2>(3000, 2); }
TEST(VerletList, PhasesTouchDisjointGrains3D) { expect_phases_touch_disjoint_grains<3>(8000, 4); }
// Odd and even layer counts (the last task takes two or three layers), the smallest layout
// (five layers, four tasks) and the paper's N = 4000 (nine layers: two phases of four tasks).
// Layers from the box edge over the cell size 1.3: 3D N = 768: 5, 4000: 9, 5200: 10, 8000: 12;
// 2D N = 1000: 22, 1100: 23, 1400: 26, 3000: 38.
TEST(VerletList, PhasesTouchDisjointGrainsOtherGrids3D) {
  expect_phases_touch_disjoint_grains<3>(768, 2);
  expect_phases_touch_disjoint_grains<3>(4000, 4);
  expect_phases_touch_disjoint_grains<3>(5200, 4);
}
TEST(VerletList, PhasesTouchDisjointGrainsOtherGrids2D) {
  expect_phases_touch_disjoint_grains<2>(1000, 2);
  expect_phases_touch_disjoint_grains<2>(1100, 2);
  expect_phases_touch_disjoint_grains<2>(1400, 2);
}

}  // namespace
}  // namespace granrheo
