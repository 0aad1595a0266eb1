// The optimised pair loop (compute_contact_forces over the Verlet list) against the O(N^2)
// reference kernel (integrate/reference_forces.hpp), and the reference kernel against the
// contact law by hand.
//
// Both kernels sum the same pair forces, in a different order (list order vs index order), and
// compute r_ij with different round-off (image table vs minimum_image of the raw difference,
// ~1e-16 L). A sum of terms t_j in another order differs by about eps sum_j |t_j| (eps = 2.2e-16
// times the ~10 terms of a grain), so forces agree to 1e-12 of the largest sum_j |f_ij| of a
// grain, the stress sums to 1e-12 of the sum of |r_ij| |f_ij| over all pairs (their M ~ 3000
// terms in another order: typically sqrt(M) eps ~ 1e-14 of it), the positive sums (energy,
// overlap ratio) to 1e-12 of their own size, and the number of contacts exactly. A pair
// missing from the list, a wrong image shift or a wrong streaming term changes a force by
// k * (its overlap) or eta * gamma_dot * L_y, far above that tolerance for any overlap beyond
// ~1e-14.
#include "integrate/contact_forces.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <vector>

#include "../../physics/support.hpp"
#include "core/strain_protocol.hpp"
#include "integrate/reference_forces.hpp"
#include "protocol/preparation.hpp"
#include "protocol/simulation.hpp"

namespace granrheo {
namespace {

constexpr double kRelative = 1e-12;

// Forces and observables of one kernel on one state.
template <int D>
struct KernelResult {
  std::array<std::vector<double>, D> acceleration;
  StepObservables observables;
};

template <int D>
ConstArrays<D> const_views(const std::array<std::vector<double>, D>& arrays) {
  ConstArrays<D> views;
  for (int d = 0; d < D; ++d) views[d] = arrays[d].data();
  return views;
}

// Runs `kernel(acceleration, observables)` into fresh result arrays.
template <int D, class Kernel>
KernelResult<D> evaluate(std::size_t n, Kernel&& kernel) {
  KernelResult<D> result;
  MutableArrays<D> acceleration;
  for (int d = 0; d < D; ++d) {
    result.acceleration[d].assign(n, 0.0);
    acceleration[d] = result.acceleration[d].data();
  }
  kernel(acceleration, &result.observables);
  return result;
}

template <int D, class Law>
KernelResult<D> optimised(const Particles<D>& particles, ConstArrays<D> velocity,
                          const VerletList<D>& list, double strain_rate, const Law& law) {
  return evaluate<D>(particles.size(), [&](MutableArrays<D> acceleration, StepObservables* obs) {
    compute_contact_forces<true>(particles, velocity, list, strain_rate, law, acceleration, obs);
  });
}

template <int D, class Law>
KernelResult<D> reference(const Particles<D>& particles, ConstArrays<D> velocity,
                          const LeesEdwards<D>& boundary, double strain_rate, const Law& law) {
  return evaluate<D>(particles.size(), [&](MutableArrays<D> acceleration, StepObservables* obs) {
    reference_contact_forces<D>(particles, velocity, boundary, strain_rate, law, acceleration, obs);
  });
}

// The contact parts of one evaluation added up (each pair once).
ContactSums total(const StepObservables& observables) {
  ContactSums sum;
  for (const ContactSums& part : observables.contact_parts) sum.add(part);
  return sum;
}

// Both evaluations recorded the same parts, bit for bit.
void expect_same_parts(const StepObservables& a, const StepObservables& b) {
  ASSERT_EQ(a.contact_parts.size(), b.contact_parts.size());
  for (std::size_t k = 0; k < a.contact_parts.size(); ++k) {
    EXPECT_EQ(0, std::memcmp(&a.contact_parts[k], &b.contact_parts[k], sizeof(ContactSums)))
        << "part " << k;
  }
}

// Scales for the round-off of the two summation orders: a sum is accurate to about
// eps * (sum of the magnitudes of its terms), not to eps * |sum| (a relaxed packing has net
// forces ~1e-8 made of pair forces ~1e-2). `force` is the largest sum_j |f_ij| / m of a grain,
// `moment` the sum over all pairs of |r_ij| |f_ij| (the scale of the stress sums), both over
// the contacts in the list (a pair missing from the list only makes the scale, and so the
// tolerance, smaller).
struct Scales {
  double force = 0.0;
  double moment = 0.0;
};

template <int D, class Law>
Scales pair_scales(const Particles<D>& particles, ConstArrays<D> velocity,
                   const VerletList<D>& list, double strain_rate, const Law& law) {
  // The half list holds each pair once: its force goes to the scales of both grains.
  std::vector<double> force(particles.size(), 0.0);
  double moment = 0.0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    for (std::size_t entry = list.offsets()[i]; entry < list.offsets()[i + 1]; ++entry) {
      const std::uint32_t j = list.neighbors()[entry];
      const Vec<D> r = list.separation(particles, i, entry);
      const double distance = norm<D>(r);
      const double overlap = particles.radius[i] + particles.radius[j] - distance;
      if (overlap <= 0.0) continue;
      double normal_velocity = strain_rate * r[1] * r[0];
      for (int d = 0; d < D; ++d) normal_velocity += (velocity[d][i] - velocity[d][j]) * r[d];
      const auto f = law.evaluate(contact::ContactRecord{
          overlap, distance, particles.radius[i], particles.radius[j], normal_velocity / distance});
      const double magnitude = std::abs(f.elastic) + std::abs(f.dissipative);
      for (const std::size_t g : {i, static_cast<std::size_t>(j)}) force[g] += magnitude;
      moment += distance * magnitude;
    }
  }
  Scales scales;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    scales.force = std::max(scales.force, force[i] / particles.mass);
  }
  scales.moment = moment;
  return scales;
}

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double difference = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    difference = std::max(difference, std::abs(a[i] - b[i]));
  return difference;
}

// difference / scale, or the bare difference where the scale is zero (no contact at all).
double relative(double difference, double scale) {
  return scale > 0.0 ? difference / scale : difference;
}

struct Comparison {
  double force = 0.0;                  // max |a_fast - a_ref| / Scales::force (all components)
  double observables = 0.0;            // max difference of the stress sums, each over its scale
  std::size_t contact_mismatches = 0;  // 1 if the numbers of contacts differ
  std::uint64_t contacts = 0;          // pairs in contact (the reference's)
};

template <int D>
Comparison compare(const KernelResult<D>& fast, const KernelResult<D>& slow, const Scales& scales) {
  Comparison c;
  double force_difference = 0.0;
  for (int d = 0; d < D; ++d) {
    force_difference =
        std::max(force_difference, max_difference(fast.acceleration[d], slow.acceleration[d]));
  }
  c.force = relative(force_difference, scales.force);
  const ContactSums f = total(fast.observables);
  const ContactSums s = total(slow.observables);
  // Sums with terms of both signs, relative to the moment scale.
  for (const auto member :
       {&ContactSums::elastic_xy, &ContactSums::dissipative_xy, &ContactSums::virial_trace}) {
    c.observables =
        std::max(c.observables, relative(std::abs(f.*member - s.*member), scales.moment));
  }
  // A sum of positive terms and a maximum, relative to their own size.
  for (const auto member :
       {&ContactSums::elastic_energy, &ContactSums::dissipation, &ContactSums::max_overlap_ratio}) {
    c.observables =
        std::max(c.observables, relative(std::abs(f.*member - s.*member), std::abs(s.*member)));
  }
  c.contact_mismatches = f.contacts == s.contacts ? 0 : 1;
  c.contacts = s.contacts;
  return c;
}

template <int D>
LeesEdwards<D> constant_strain(const Box<D>& box, double gamma, double rate) {
  return LeesEdwards<D>(
      box, [gamma](double) { return gamma; }, [rate](double) { return rate; });
}

// --- the reference kernel against the contact law by hand ------------------------------------

// Two grains in contact through the sheared y boundary (strain 1.9, the offset wraps modulo
// L_x): A just above y = 0, B just below y = L_y at the x that puts B's image one period down
// at r_A - dr. By paper eqs. 1-2 with n = dr / |dr| and v_n = [(v_A - v_B) + gamma_dot dr_y e_x].n:
//   f = [k (sigma - |dr|) - eta v_n] n on A, -f on B,
//   elastic_xy = dr_x k (sigma - |dr|) n_y, one contact.
template <int D>
void expect_reference_pair_by_hand() {
  constexpr double kSide = 6.0, kGamma = 1.9, kRate = 0.4, kK = 1.3, kEta = 0.7;
  Vec<D> dr{}, a{}, va{}, vb{};
  if constexpr (D == 3) {
    dr = {0.35, 0.55, -0.25};
    va = {0.05, -0.1, 0.02};
    vb = {-0.03, 0.1, 0.0};
  } else {
    dr = {0.35, 0.6};
    va = {0.05, -0.1};
    vb = {-0.03, 0.1};
  }
  a.fill(3.0);
  a[1] = 0.2;
  Vec<D> b;
  for (int d = 0; d < D; ++d) b[d] = a[d] - dr[d];
  b[1] += kSide;
  b[0] = std::fmod(b[0] + kGamma * kSide, kSide);
  auto particles = testing::grains_at<D>({a, b}, {0.5, 0.4});
  for (int d = 0; d < D; ++d) {
    particles.velocity[d][0] = va[d];
    particles.velocity[d][1] = vb[d];
  }
  const auto boundary = constant_strain<D>(Box<D>::cube(kSide), kGamma, kRate);
  const auto law = contact::spring_dashpot(kK, kEta);
  const auto result =
      reference<D>(particles, const_views<D>(particles.velocity), boundary, kRate, law);

  const double distance = norm<D>(dr);
  Vec<D> n;
  for (int d = 0; d < D; ++d) n[d] = dr[d] / distance;
  double vn = kRate * dr[1] * n[0];
  for (int d = 0; d < D; ++d) vn += (va[d] - vb[d]) * n[d];
  const double elastic = kK * (0.9 - distance);
  const double dissipative = -kEta * vn;
  ASSERT_GT(elastic, 0.1);                  // a real overlap
  ASSERT_GT(std::abs(kRate * dr[1]), 0.1);  // the streaming term matters
  const double scale = elastic + std::abs(dissipative);
  for (int d = 0; d < D; ++d) {
    EXPECT_NEAR(result.acceleration[d][0], (elastic + dissipative) * n[d], 1e-12 * scale);
    EXPECT_NEAR(result.acceleration[d][1], -(elastic + dissipative) * n[d], 1e-12 * scale);
  }
  const ContactSums sums = total(result.observables);
  EXPECT_EQ(sums.contacts, 1u);
  EXPECT_NEAR(sums.elastic_xy, dr[0] * elastic * n[1], 1e-12 * scale);
  EXPECT_NEAR(sums.dissipative_xy, dr[0] * dissipative * n[1], 1e-12 * scale);
  EXPECT_NEAR(sums.virial_trace, (elastic + dissipative) * distance, 1e-12 * scale);
  EXPECT_NEAR(sums.elastic_energy, 0.5 * elastic * elastic / kK, 1e-12 * scale);
  // overlap / smaller diameter (0.8)
  EXPECT_NEAR(sums.max_overlap_ratio, (0.9 - distance) / 0.8, 1e-12);
}

TEST(ReferenceKernel, PairThroughShearedBoundaryByHand2D) { expect_reference_pair_by_hand<2>(); }
TEST(ReferenceKernel, PairThroughShearedBoundaryByHand3D) { expect_reference_pair_by_hand<3>(); }

// A box edge of at most twice the contact distance (here 2.0 for unit diameters) could hold a
// pair touching through two images, which one minimum image cannot represent.
TEST(ReferenceKernel, RejectsBoxTooSmallForOneImage) {
  auto particles = testing::grains_at<2>({{0.5, 0.5}, {1.2, 0.5}}, {0.5, 0.5});
  const auto boundary = LeesEdwards<2>::periodic(Box<2>::cube(2.0));
  std::array<std::vector<double>, 2> a{std::vector<double>(2), std::vector<double>(2)};
  EXPECT_THROW(reference_contact_forces<2>(particles, const_views<2>(particles.velocity), boundary,
                                           0.0, contact::spring_dashpot(1.0, 1.0),
                                           {a[0].data(), a[1].data()}, nullptr),
               std::invalid_argument);
}

// --- optimised vs reference on random packings -------------------------------------------------

// Random (unrelaxed) placement of the paper's mix at phi = 0.7: many overlaps of every size,
// including pairs through every face and corner of the box. Velocities uniform in [-0.1, 0.1),
// strain rate 0.37 (large, so the streaming term is of the same size as the peculiar part).
template <int D, class Law>
void expect_optimised_matches_reference(std::int64_t grains, const Law& law) {
  for (double gamma : {0.0, 0.3, 1.9}) {
    auto packing = protocol::random_packing<D>(testing::paper_mix(grains, 0.7, 11));
    testing::randomize_velocities(packing.particles, 0.1, 5);
    const double rate = 0.37;
    const auto boundary = constant_strain<D>(packing.box, gamma, rate);
    VerletList<D> list(2.0 * packing.particles.max_radius(), 0.3);
    list.build(packing.particles, boundary);  // wraps and reorders; both kernels see the result
    const auto& p = packing.particles;
    const auto fast = optimised<D>(p, const_views<D>(p.velocity), list, rate, law);
    const auto slow = reference<D>(p, const_views<D>(p.velocity), boundary, rate, law);
    const Comparison c =
        compare<D>(fast, slow, pair_scales<D>(p, const_views<D>(p.velocity), list, rate, law));
    std::cout << "[kernels] D=" << D << " N=" << grains << " gamma=" << gamma
              << " contacts=" << c.contacts << " force_rel=" << c.force
              << " observables_rel=" << c.observables << "\n";
    EXPECT_GT(2 * c.contacts, static_cast<std::uint64_t>(grains));  // a dense contact network
    EXPECT_LT(c.force, kRelative) << "gamma=" << gamma;
    EXPECT_LT(c.observables, kRelative) << "gamma=" << gamma;
    EXPECT_EQ(c.contact_mismatches, 0u) << "gamma=" << gamma;
    // The dissipative sum is not trivially zero (the velocities matter in this check).
    EXPECT_GT(std::abs(total(slow.observables).dissipative_xy), 1e-3);
  }
}

TEST(OptimisedKernel, MatchesReferenceOnRandomPacking2D) {
  expect_optimised_matches_reference<2>(600, contact::spring_dashpot(1.0, 1.0));
}
TEST(OptimisedKernel, MatchesReferenceOnRandomPacking3D) {
  expect_optimised_matches_reference<3>(800, contact::spring_dashpot(1.0, 1.0));
}
// Every other law of AnyLaw, through the same loop (contact/laws.hpp).
TEST(OptimisedKernel, MatchesReferenceOnRandomPackingHertz2D) {
  expect_optimised_matches_reference<2>(600, contact::hertz(1.0, 1.0));
}
TEST(OptimisedKernel, MatchesReferenceOnRandomPackingHertz3D) {
  expect_optimised_matches_reference<3>(800, contact::hertz(1.0, 1.0));
}

// --- the correction pass (the step's further evaluations) against the reference ---------------

// SllodLeapfrog evaluates the forces twice per step at the same positions: the first evaluation
// (find_task, through find_and_add_in_team there and find_and_apply here) finds the contacts,
// add_in_team reuses them with new velocities. On the random packing above, the
// contacts are found with one set of velocities and the correction pass is run with another;
// its forces and observables must match the reference kernel's for the second set to round-off,
// outside any parallel region and inside a region of two threads, with the same bits.
template <int D>
void expect_correction_pass_matches_reference(std::int64_t grains) {
  const auto law = contact::spring_dashpot(1.0, 1.0);
  auto packing = protocol::random_packing<D>(testing::paper_mix(grains, 0.7, 11));
  const double gamma = 0.3, rate = 0.37;
  const auto boundary = constant_strain<D>(packing.box, gamma, rate);
  VerletList<D> list(2.0 * packing.particles.max_radius(), 0.3);
  testing::randomize_velocities(packing.particles, 0.1, 5);
  list.build(packing.particles, boundary);
  const Particles<D> first = packing.particles;
  Particles<D> second = packing.particles;
  testing::randomize_velocities(second, 0.1, 6);
  const auto& p = packing.particles;
  ContactSet<D> contacts;
  auto correction = [&](int threads) {
    return evaluate<D>(p.size(), [&](MutableArrays<D> acceleration, StepObservables* obs) {
      std::array<std::vector<double>, D> scratch;
      MutableArrays<D> first_acceleration;
      for (int d = 0; d < D; ++d) {
        scratch[d].assign(p.size(), 0.0);
        first_acceleration[d] = scratch[d].data();
      }
      contacts.template find_and_apply<false>(p, const_views<D>(first.velocity), list, rate, law,
                                              first_acceleration, nullptr);
      contacts.prepare(p.size(), list, obs);
      if (threads == 1) {
        contacts.template add_in_team<true>(p, const_views<D>(second.velocity), list, rate, law,
                                            acceleration, obs);
      } else {
        int team = 0;
#pragma omp parallel num_threads(threads)
        {
#pragma omp single
          team = omp_get_num_threads();
          contacts.template add_in_team<true>(p, const_views<D>(second.velocity), list, rate, law,
                                              acceleration, obs);
        }
        EXPECT_EQ(team, threads);  // the phases were shared, not run by a team of one
      }
    });
  };
  const auto serial = correction(1);
  const auto threaded = correction(2);
  const auto slow = reference<D>(p, const_views<D>(second.velocity), boundary, rate, law);
  const Comparison c =
      compare<D>(serial, slow, pair_scales<D>(p, const_views<D>(second.velocity), list, rate, law));
  EXPECT_GT(2 * c.contacts, static_cast<std::uint64_t>(grains));
  EXPECT_LT(c.force, kRelative);
  EXPECT_LT(c.observables, kRelative);
  EXPECT_EQ(c.contact_mismatches, 0u);
  // The second velocities matter: with the first ones the dissipative sum differs.
  const auto with_first = reference<D>(p, const_views<D>(first.velocity), boundary, rate, law);
  EXPECT_GT(std::abs(total(with_first.observables).dissipative_xy -
                     total(slow.observables).dissipative_xy),
            1e-3);
  for (int d = 0; d < D; ++d) {
    EXPECT_EQ(0, std::memcmp(serial.acceleration[d].data(), threaded.acceleration[d].data(),
                             p.size() * sizeof(double)));
  }
  expect_same_parts(serial.observables, threaded.observables);
}

TEST(OptimisedKernel, CorrectionPassMatchesReference2D) {
  expect_correction_pass_matches_reference<2>(600);
}
TEST(OptimisedKernel, CorrectionPassMatchesReference3D) {
  expect_correction_pass_matches_reference<3>(800);
}

// --- the neighbor list stays complete during an oscillatory shear run -------------------------

// protocol::Simulation under the paper's protocol with gamma0 = 1, omega = 0.05, dt = 0.2
// (strain up to 2, rate up to 0.05) for 1000 steps (1.6 cycles). Before every step the test does
// what SllodLeapfrog::step does first (set the time, rebuild if needs_rebuild(), refresh the
// image table; all idempotent, so the run is unchanged) and keeps a copy of the grains, which
// step n then sees with this list. Both kernels are evaluated on that state (positions and
// half-step velocities; any velocities serve, both kernels get the same) every 5th step and at
// the last step of every list (needs_rebuild() after the step: the oldest list the engine
// uses). Any pair the rebuild criterion let slip out of the list while it overlaps shows up as a
// force difference above the tolerance.
struct ShearRunReport {
  std::int64_t builds = 0;
  std::int64_t checks = 0;
  std::int64_t stale_checks = 0;  // checks of a list at its last step before a rebuild
  std::int64_t failures = 0;      // checks whose forces differ beyond the tolerance
  double worst_force = 0.0;
};

template <int D>
ShearRunReport run_sheared(protocol::Packing<D> packing, bool ignore_displacement, Step steps) {
  const StrainProtocol strain = StrainProtocol::oscillatory(1.0, 0.05);
  LeesEdwards<D> boundary(
      packing.box, [strain](double t) { return strain.strain(t); },
      [strain](double t) { return strain.strain_rate(t); });
  const auto law = contact::spring_dashpot(1.0, 1.0);
  protocol::Simulation<D> simulation(std::move(packing.particles), std::move(boundary), law, 0.2,
                                     0.3);
  auto& list = simulation.list;
  ShearRunReport report;
  Particles<D> state;
  for (Step n = 0; n < steps; ++n) {
    simulation.boundary.set_time(time_at(n, 0.2));
    if (list.needs_rebuild()) list.build(simulation.particles, simulation.boundary);
    list.update_images(simulation.boundary);
    state = simulation.particles;
    // The sabotaged variant forgets the peculiar displacements (keeps only the strain part):
    // each step then sees only its own displacement.
    if (ignore_displacement) {
      for (auto& component : list.displacement_arrays()) {
        std::fill(component.begin(), component.end(), 0.0);
      }
    }
    simulation.step(n);  // leaves the boundary at t_n and the list as it was
    const bool last_use = list.needs_rebuild();
    if (n % 5 != 0 && !last_use) continue;
    const double rate = simulation.boundary.strain_rate();
    const ConstArrays<D> velocity = const_views<D>(state.velocity);
    const auto fast = optimised<D>(state, velocity, list, rate, law);
    const auto slow = reference<D>(state, velocity, simulation.boundary, rate, law);
    const Comparison c = compare<D>(fast, slow, pair_scales<D>(state, velocity, list, rate, law));
    ++report.checks;
    if (last_use) ++report.stale_checks;
    report.worst_force = std::max(report.worst_force, c.force);
    if (!(c.force < kRelative) || !(c.observables < kRelative) || c.contact_mismatches != 0) {
      ++report.failures;
    }
  }
  report.builds = list.builds();
  return report;
}

// A FIRE-relaxed packing of the paper's mix (jammed: 2D at phi = 0.85, 3D at 0.7), prepared
// once per dimension for all tests of this file.
template <int D>
const protocol::Packing<D>& jammed_packing() {
  static const protocol::Packing<D> packing = [] {
    auto spec = testing::paper_mix(D == 2 ? 400 : 350, D == 2 ? 0.85 : 0.7, 3);
    spec.fire.force_tolerance = 1e-8;  // a mechanically stable start; tighter is not needed
    spec.fire.max_iterations = 100000;
    return protocol::prepare_packing<D>(spec);
  }();
  return packing;
}

template <int D>
void expect_list_complete_under_shear() {
  const auto& packing = jammed_packing<D>();
  ASSERT_TRUE(packing.relaxation.converged);
  const auto report = run_sheared<D>(packing, false, 1000);
  std::cout << "[shear-list] D=" << D << " N=" << packing.particles.size()
            << " builds=" << report.builds << " checks=" << report.checks
            << " stale_checks=" << report.stale_checks << " worst_force_rel=" << report.worst_force
            << "\n";
  // Observed worst: ~5e-14 in 2D, from the position round-off eps * |x| ~ 4e-15 (positions are
  // not wrapped between builds) times k, over pair forces ~0.1.
  EXPECT_EQ(report.failures, 0);
  EXPECT_LT(report.worst_force, kRelative);
  // Lists were rebuilt many times (the strain traverses 3.2 over 1.6 cycles, at most
  // skin / sigma_max = 0.3 per list) and each was checked at its oldest; a list lived several
  // steps on average (otherwise the check would be vacuous).
  EXPECT_GT(report.builds, 10);
  EXPECT_GE(report.stale_checks, report.builds - 2);
  EXPECT_LT(report.builds, 1000 / 3);
}

TEST(OptimisedKernel, ListStaysCompleteUnderOscillatoryShear2D) {
  expect_list_complete_under_shear<2>();
}
TEST(OptimisedKernel, ListStaysCompleteUnderOscillatoryShear3D) {
  expect_list_complete_under_shear<3>();
}

// The check above can fail: with the peculiar displacements ignored, the list is kept until the
// strain alone exhausts the skin, the grains' non-affine motion brings unlisted pairs into
// contact, and the forces differ from the reference.
TEST(OptimisedKernel, ShearCheckDetectsAListThatIgnoresDisplacements) {
  const auto report = run_sheared<2>(jammed_packing<2>(), true, 1000);
  std::cout << "[shear-list sabotaged] builds=" << report.builds
            << " failing_steps=" << report.failures << " worst_force_rel=" << report.worst_force
            << "\n";
  EXPECT_GT(report.failures, 0);
}

// The phased task order makes the sums independent of the thread count: 1, 2 and 3 threads give
// the same bits for forces and observables (the integrator and the stress depend on nothing
// else that threads could reorder).
template <int D>
void expect_same_bits_for_any_thread_count(std::int64_t grains) {
  auto packing = protocol::random_packing<D>(testing::paper_mix(grains, 0.7, 13));
  testing::randomize_velocities(packing.particles, 0.1, 3);
  const auto boundary = constant_strain<D>(packing.box, 0.4, 0.2);
  VerletList<D> list(2.0 * packing.particles.max_radius(), 0.3);
  list.build(packing.particles, boundary);
  const auto& p = packing.particles;
  const auto law = contact::spring_dashpot(1.0, 1.0);
  const int threads_before = omp_get_max_threads();
  std::vector<KernelResult<D>> results;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    results.push_back(optimised<D>(p, const_views<D>(p.velocity), list, 0.2, law));
  }
  omp_set_num_threads(threads_before);
  for (std::size_t k = 1; k < results.size(); ++k) {
    for (int d = 0; d < D; ++d) EXPECT_EQ(results[k].acceleration[d], results[0].acceleration[d]);
    expect_same_parts(results[k].observables, results[0].observables);
  }
}

TEST(OptimisedKernel, SameBitsForAnyThreadCount2D) {
  expect_same_bits_for_any_thread_count<2>(3000);
}
TEST(OptimisedKernel, SameBitsForAnyThreadCount3D) {
  expect_same_bits_for_any_thread_count<3>(6000);
}

// --- the at-rest path (FIRE) --------------------------------------------------------------------

// find_and_apply_at_rest reads no velocities; with zero velocities and strain rate the general
// path computes a zero normal velocity, so the dashpot adds -eta * 0 to a positive elastic force
// and both must give the same bits (compared as bytes, so that -0.0 against 0.0 or two NaNs
// would also show). The at-rest forces are also checked against the reference kernel, so that a
// loop that skipped its contacts in both paths could not pass.
template <int D>
void expect_at_rest_same_bits(std::int64_t grains) {
  auto packing = protocol::random_packing<D>(testing::paper_mix(grains, 0.7, 17));
  const auto boundary = LeesEdwards<D>::periodic(packing.box);
  VerletList<D> list(2.0 * packing.particles.max_radius(), 0.3);
  list.build(packing.particles, boundary);
  const auto& p = packing.particles;
  const auto law = contact::spring_dashpot(1.0, 1.0);
  std::array<std::vector<double>, D> zero;
  for (int d = 0; d < D; ++d) zero[d].assign(p.size(), 0.0);
  const auto general = optimised<D>(p, const_views<D>(zero), list, 0.0, law);
  ContactSet<D> contacts;
  auto at_rest = evaluate<D>(p.size(), [&](MutableArrays<D> acceleration, StepObservables*) {
    contacts.find_and_apply_at_rest(p, list, law, acceleration);
  });
  for (int d = 0; d < D; ++d) {
    ASSERT_EQ(at_rest.acceleration[d].size(), general.acceleration[d].size());
    EXPECT_EQ(std::memcmp(at_rest.acceleration[d].data(), general.acceleration[d].data(),
                          general.acceleration[d].size() * sizeof(double)),
              0)
        << "dimension " << d;
  }
  EXPECT_GT(contacts.size(list), static_cast<std::size_t>(grains));
  // The reference's observables are compared with the general path's (at_rest records none).
  at_rest.observables = general.observables;
  const auto slow = reference<D>(p, const_views<D>(zero), boundary, 0.0, law);
  const Comparison c =
      compare<D>(at_rest, slow, pair_scales<D>(p, const_views<D>(zero), list, 0.0, law));
  EXPECT_LT(c.force, kRelative);
}

TEST(OptimisedKernel, AtRestPathHasTheSameBits2D) { expect_at_rest_same_bits<2>(800); }
TEST(OptimisedKernel, AtRestPathHasTheSameBits3D) { expect_at_rest_same_bits<3>(1200); }

// A frictional law's step against the reference (reference_frictional_forces): a packing
// sheared for 40 steps at rate 0.05 (stretches kept over contact lives and list rebuilds), then
// one more step without velocity corrections, so that its one evaluation sees the predicted
// velocities and spins v + (dt/2) a, w + (dt/2) alpha. The engine's forces (less the SLLOD term
// -gamma_dot v*_y e_x), angular accelerations (torque / (c m R^2)) and kept stretches against
// the reference's, from the engine's history before the step keyed by ids. Tolerances as above:
// 1e-12 of the largest pair force for forces and torques, and of the largest stretch.
template <int D, class Law>
void expect_frictional_step_matches_reference(const Law& law) {
  protocol::PackingSpec spec = testing::paper_mix(400, D == 3 ? 0.67 : 0.87, 11);
  spec.fire.force_tolerance = 1e-6;
  spec.fire.max_iterations = 20000;
  protocol::Packing<D> packing = protocol::prepare_packing<D>(spec);
  testing::randomize_velocities(packing.particles, 0.02, 5);
  const double rate = 0.05, dt = 0.1;
  const auto make_boundary = [&] {
    return LeesEdwards<D>(
        packing.box, [rate](double t) { return 0.3 + rate * t; }, [rate](double) { return rate; });
  };
  protocol::Simulation<D> simulation(packing.particles, make_boundary(), law, dt, 0.3, 0);
  auto& p = simulation.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int a = 0; a < Particles<D>::kSpinComponents; ++a) {
      p.spin[a][i] = 0.05 * std::sin(1.7 * static_cast<double>(i) + a);
    }
  }
  constexpr Step kWarmup = 40;
  for (Step n = 0; n < kWarmup; ++n) simulation.step(n);
  ASSERT_GT(simulation.list.builds(), 1);
  using Integrator = SllodLeapfrog<D, Law>;
  const auto& history = std::get<Integrator>(simulation.integrator).history();

  // The state before step kWarmup, and the history by ids.
  const Particles<D> before = p;
  std::array<std::vector<double>, D> predicted;
  for (int d = 0; d < D; ++d) {
    predicted[d].resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      predicted[d][i] = p.velocity[d][i] + 0.5 * dt * p.acceleration[d][i];
    }
  }
  std::vector<std::array<double, 3>> spin(p.size()), half_spin(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int a = 0; a < Particles<D>::kSpinComponents; ++a) {
      const int axis = D == 2 ? 2 : a;
      half_spin[i][axis] = p.spin[a][i];
      spin[i][axis] = p.spin[a][i] + 0.5 * dt * p.spin_acceleration[a][i];
    }
  }
  const auto history_by_ids = [&](const Particles<D>& grains, const auto& h) {
    ReferenceHistory<D> by_ids;
    const auto& list = simulation.list;
    for (std::size_t i = 0; i < grains.size(); ++i) {
      for (std::uint32_t e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e) {
        if (!h.kept(e)) continue;
        const std::uint32_t j = list.neighbors()[e];
        const bool ordered = grains.id[i] < grains.id[j];
        const double sign = ordered ? 1.0 : -1.0;
        auto& pair = by_ids.pairs[ordered ? std::pair{grains.id[i], grains.id[j]}
                                          : std::pair{grains.id[j], grains.id[i]}];
        for (int d = 0; d < D; ++d) {
          pair.stretch[d] = sign * h.values(d)[e];
          pair.separation[d] = sign * h.values(D + d)[e];
        }
      }
    }
    return by_ids;
  };
  const ReferenceHistory<D> kept_before = history_by_ids(before, history);
  ASSERT_GT(kept_before.pairs.size(), before.size());

  LeesEdwards<D> boundary = make_boundary();
  boundary.set_time(time_at(kWarmup, dt));
  std::array<std::vector<double>, D> reference_acceleration;
  MutableArrays<D> views;
  for (int d = 0; d < D; ++d) {
    reference_acceleration[d].assign(p.size(), 0.0);
    views[d] = reference_acceleration[d].data();
  }
  std::vector<std::array<double, 3>> reference_torque;
  ReferenceHistory<D> reference_kept;
  reference_frictional_forces<D>(before, const_views<D>(predicted), spin, half_spin, boundary, rate,
                                 dt, law, kept_before, views, reference_torque, reference_kept);

  simulation.step(kWarmup);
  double largest = 0.0, largest_stretch = 0.0;
  for (const auto& [key, pair] : reference_kept.pairs) {
    largest_stretch = std::max(largest_stretch, norm<D>(pair.stretch));
  }
  for (std::size_t i = 0; i < before.size(); ++i) {
    for (int d = 0; d < D; ++d) largest = std::max(largest, std::abs(reference_acceleration[d][i]));
  }
  ASSERT_GT(largest_stretch, 1e-4);
  for (std::size_t k = 0; k < before.size(); ++k) {
    const std::uint32_t id = before.id[k];
    const std::size_t i = testing::index_of(p, id);
    for (int d = 0; d < D; ++d) {
      double expected = reference_acceleration[d][k];
      if (d == 0) expected -= rate * predicted[1][k];  // the SLLOD term
      EXPECT_NEAR(p.acceleration[d][i], expected, kRelative * largest) << "grain " << id;
    }
    const double radius = before.radius[k];
    for (int a = 0; a < Particles<D>::kSpinComponents; ++a) {
      const int axis = D == 2 ? 2 : a;
      EXPECT_NEAR(p.spin_acceleration[a][i], reference_torque[k][axis] / (radius * radius),
                  kRelative * largest / (radius * radius))
          << "grain " << id;
    }
  }
  const ReferenceHistory<D> kept_after = history_by_ids(p, history);
  EXPECT_EQ(kept_after.pairs.size(), reference_kept.pairs.size());
  for (const auto& [key, pair] : reference_kept.pairs) {
    const auto found = kept_after.pairs.find(key);
    ASSERT_NE(found, kept_after.pairs.end());
    for (int d = 0; d < D; ++d) {
      EXPECT_NEAR(found->second.stretch[d], pair.stretch[d], kRelative * largest_stretch);
      EXPECT_NEAR(found->second.separation[d], pair.separation[d], 1e-12);
    }
  }
  std::cout << "[friction reference] D=" << D << " contacts " << reference_kept.pairs.size() << " ("
            << kept_before.pairs.size() << " kept from before), largest stretch " << largest_stretch
            << "\n";
}

const contact::LinearFriction kLinearFriction{contact::spring_dashpot(1.0, 1.0),
                                              {2.0 / 7.0, 0.5, 0.3}};
// Hertz-Mindlin: every force and the tangential spring and dashpot scale with sqrt(R* delta).
const contact::HertzMindlin kHertzMindlin{contact::hertz(1.0, 1.0), {2.0 / 7.0, 0.5, 0.3}};

TEST(OptimisedKernel, FrictionalStepMatchesReference2D) {
  expect_frictional_step_matches_reference<2>(kLinearFriction);
}
TEST(OptimisedKernel, FrictionalStepMatchesReference3D) {
  expect_frictional_step_matches_reference<3>(kLinearFriction);
}
TEST(OptimisedKernel, HertzMindlinStepMatchesReference2D) {
  expect_frictional_step_matches_reference<2>(kHertzMindlin);
}
TEST(OptimisedKernel, HertzMindlinStepMatchesReference3D) {
  expect_frictional_step_matches_reference<3>(kHertzMindlin);
}

}  // namespace
}  // namespace granrheo
