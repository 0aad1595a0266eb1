// The integrator's stability analysis (integrate/stability.hpp): the scheme's limits against
// those derived by hand, and the contact spectrum against a dense eigensolver.
#include "integrate/stability.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "../../physics/support.hpp"
#include "contact/laws.hpp"
#include "protocol/preparation.hpp"
#include "space/lees_edwards.hpp"

namespace granrheo {
namespace {

// Dashpot alone (k = 0), h = c dt, on (dt v_{n-1/2}, dt^2 a_{n-1}); the position only adds the
// free mode's eigenvalue 1.
//   predictor alone: A = -h (U + B/2): map [[1 - h, -h/2], [-h, -h/2]], trace 1 - 3h/2,
//     determinant -h/2; Jury's conditions for x^2 - T x + D: |D| < 1, 1 - T + D > 0 and
//     1 + T + D = 2 - 2h > 0, so h < 1;
//   one correction: A = -h (U + A0/2), A0 = -h (U + B/2): trace 1 - h + 3h^2/4, determinant
//     h^2/4, 1 - T + D = h - h^2/2 > 0, so h < 2.
TEST(StepMap, DashpotAloneLimitsDerivedByHand) {
  const double dt = 0.2, eta = 1.0, mass = 1.0;
  // The limit is where an eigenvalue reaches modulus 1: to the bisection's and the
  // eigensolver's precision (a double root at the limit of one correction, ~1e-8).
  EXPECT_NEAR(stable_eigenvalue_limit(dt, 0.0, eta, mass, 0) * eta * dt / mass, 1.0, 1e-6);
  EXPECT_NEAR(stable_eigenvalue_limit(dt, 0.0, eta, mass, 1) * eta * dt / mass, 2.0, 1e-6);
}

// Spring alone: the forces do not depend on velocity, so every number of corrections is the
// leapfrog, stable for omega dt < 2 (Hairer, Lubich & Wanner, Acta Numerica 12 (2003) 399).
TEST(StepMap, SpringAloneIsTheLeapfrogLimit) {
  const double dt = 0.2, k = 1.0, mass = 1.0;
  for (int corrections = 0; corrections <= 2; ++corrections) {
    const double lambda = stable_eigenvalue_limit(dt, k, 0.0, mass, corrections);
    EXPECT_NEAR(std::sqrt(k * lambda / mass) * dt, 2.0, 1e-5) << corrections;
  }
}

// The predictor alone, dashpot alone at h = 1/2: the eigenvalues of the 2x2 map above solve
// x^2 - x/4 - 1/4 = 0, x = (1/4 +- sqrt(17/16)) / 2; with a weak spring (omega dt)^2 = 1e-12 the
// free mode's eigenvalue 1 moves by ~1e-12 only, so the radius is that 1.
TEST(StepMap, MapHasTheEigenvaluesDerivedByHand) {
  const std::array<double, 9> map = step_map(0.0, 0.5, 0);
  // Rows: X' = X + U', U' = U + A, B' = A, with A = -h (U + B/2).
  EXPECT_DOUBLE_EQ(map[0], 1.0);
  EXPECT_DOUBLE_EQ(map[1], 0.5);
  EXPECT_DOUBLE_EQ(map[2], -0.25);
  EXPECT_DOUBLE_EQ(map[4], 0.5);
  EXPECT_DOUBLE_EQ(map[7], -0.5);
  EXPECT_DOUBLE_EQ(map[8], -0.25);
  Eigen::Matrix2d velocity_block;
  velocity_block << map[4], map[5], map[7], map[8];
  const auto eigenvalues = Eigen::EigenSolver<Eigen::Matrix2d>(velocity_block).eigenvalues();
  const double root = std::sqrt(17.0 / 16.0);
  const double largest = std::max(std::abs(eigenvalues[0]), std::abs(eigenvalues[1]));
  EXPECT_NEAR(largest, (0.25 + root) / 2.0, 1e-14);
  EXPECT_NEAR(step_map_spectral_radius(1e-12, 0.5, 0), 1.0, 1e-9);
}

// The limits docs/physics.md prints ("The stability check before the first step"), for
// k = eta = m = 1: the doc rounds the computed values down to three decimals, so each is checked
// as floor(1000 x) / 1000. The closest to a rounding boundary, 1.435978 (two corrections), lies
// 2e-5 below 1.436, far beyond the bisection's precision (60 halvings of a 1% grid step).
// floor(1000 x) / 1000 is the double nearest the printed decimal, as the literal is: compared
// exactly.
double rounded_down(double x) { return std::floor(1000.0 * x) / 1000.0; }

// Dashpot alone: c dt = 1 and 2 are derived above; two corrections 1.477, three 2 (the doc's
// "dashpot alone" column).
TEST(StepMap, DashpotAloneLimitsOfMoreCorrections) {
  const double dt = 0.2, eta = 1.0, mass = 1.0;
  EXPECT_EQ(rounded_down(stable_eigenvalue_limit(dt, 0.0, eta, mass, 2) * eta * dt / mass), 1.477);
  // As the derived limits above: to the bisection's and the eigensolver's precision.
  EXPECT_NEAR(stable_eigenvalue_limit(dt, 0.0, eta, mass, 3) * eta * dt / mass, 2.0, 1e-6);
}

// The paper's parameters (k = eta = m = 1, dt = 0.2): for a mode of eigenvalue lambda,
// (omega dt)^2 = 0.04 lambda and c dt = 0.2 lambda; the spring lowers the dashpot's limits
// a little. The doc's "dt = 0.2, with the spring" column: c dt and lambda for the predictor
// alone, one (the default), two and three corrections.
TEST(StepMap, PaperParametersLimitsAsDocumented) {
  struct Limit {
    int corrections;
    double damping_dt;  // c dt, rounded down
    double lambda;      // the eigenvalue limit, rounded down
  };
  for (const Limit& limit : {Limit{0, 0.952, 4.761}, Limit{1, 1.825, 9.128}, Limit{2, 1.435, 7.179},
                             Limit{3, 1.910, 9.554}}) {
    const double lambda = stable_eigenvalue_limit(0.2, 1.0, 1.0, 1.0, limit.corrections);
    EXPECT_EQ(rounded_down(lambda * 0.2), limit.damping_dt) << limit.corrections;
    EXPECT_EQ(rounded_down(lambda), limit.lambda) << limit.corrections;
    // largest_stable_dt inverts the limit (to the bisection's precision).
    EXPECT_NEAR(largest_stable_dt(lambda, 1.0, 1.0, 1.0, limit.corrections), 0.2, 1e-6)
        << limit.corrections;
  }
}

// The contacts of `grains` in a periodic box at rest, found by the engine's first evaluation
// (its list reorders the grains).
template <int D>
void find_contacts(Particles<D>& grains, const Box<D>& box, ContactSet<D>& contacts) {
  VerletList<D> list(2.0 * grains.max_radius(), 0.3);
  LeesEdwards<D> boundary = LeesEdwards<D>::periodic(box);
  boundary.set_time(0.0);
  list.build(grains, boundary);
  list.update_images(boundary);
  std::array<std::vector<double>, D> scratch;
  MutableArrays<D> acceleration;
  for (int d = 0; d < D; ++d) {
    scratch[d].assign(grains.size(), 0.0);
    acceleration[d] = scratch[d].data();
  }
  contacts.find_and_apply_at_rest(grains, list, contact::spring_dashpot(1.0, 1.0), acceleration);
}

// Contacts by trying every pair of a packing in a periodic box at zero strain (the oracle),
// and L assembled densely from them, each contact weighted by `weight(overlap, R_i, R_j)` (1 for
// the linear law).
template <int D, class Weight>
Eigen::MatrixXd dense_contact_matrix(const protocol::Packing<D>& packing, Weight&& weight) {
  const Particles<D>& grains = packing.particles;
  const std::size_t n = grains.size();
  Eigen::MatrixXd matrix =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n * D), static_cast<Eigen::Index>(n * D));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      std::array<double, D> separation;
      double squared = 0.0;
      for (int d = 0; d < D; ++d) {
        const double length = packing.box.length[d];
        double s = grains.position[d][i] - grains.position[d][j];
        s -= length * std::round(s / length);
        separation[d] = s;
        squared += s * s;
      }
      const double contact = grains.radius[i] + grains.radius[j];
      if (squared >= contact * contact) continue;
      const double w = weight(contact - std::sqrt(squared), grains.radius[i], grains.radius[j]);
      for (int a = 0; a < D; ++a) {
        for (int b = 0; b < D; ++b) {
          const double block = w * separation[a] * separation[b] / squared;
          const auto ia = static_cast<Eigen::Index>(i * D + a);
          const auto ib = static_cast<Eigen::Index>(i * D + b);
          const auto ja = static_cast<Eigen::Index>(j * D + a);
          const auto jb = static_cast<Eigen::Index>(j * D + b);
          matrix(ia, ib) += block;
          matrix(ja, jb) += block;
          matrix(ia, jb) -= block;
          matrix(ja, ib) -= block;
        }
      }
    }
  }
  return matrix;
}

// A small jammed packing of the paper's mix (120 disks or 200 spheres), relaxed to 1e-8.
template <int D>
protocol::Packing<D> small_jammed_packing(double phi) {
  auto spec = testing::paper_mix(D == 2 ? 120 : 200, phi, 7);
  spec.fire.force_tolerance = 1e-8;
  spec.fire.max_iterations = 100000;
  return protocol::prepare_packing<D>(spec);
}

template <int D>
void expect_spectrum_brackets_largest_eigenvalue(double phi) {
  protocol::Packing<D> packing = small_jammed_packing<D>(phi);
  ContactSet<D> contacts;
  find_contacts(packing.particles, packing.box, contacts);
  const ContactSpectrum spectrum =
      contact_spectrum<D>(packing.particles.size(), contacts, 5000, 1e-13);
  const Eigen::VectorXd eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
          dense_contact_matrix(packing, [](double, double, double) { return 1.0; }),
          Eigen::EigenvaluesOnly)
          .eigenvalues();
  const double largest = eigenvalues.maxCoeff();
  std::cout << "[spectrum] D=" << D << " contacts=" << spectrum.contacts << " exact=" << largest
            << " lower=" << spectrum.lower << " upper=" << spectrum.upper
            << " iterations=" << spectrum.iterations << "\n";
  ASSERT_GT(spectrum.contacts, packing.particles.size());  // jammed: Z > 2
  // A Rayleigh quotient never exceeds the largest eigenvalue (to round-off), and the power
  // iteration, run to a change of 1e-13, has reached it to a part in 1e4 on these networks.
  EXPECT_LE(spectrum.lower, largest * (1.0 + 1e-12));
  EXPECT_GE(spectrum.lower, largest * (1.0 - 1e-4));
  EXPECT_GE(spectrum.upper, largest);
}

// The Hertzian law's weights sqrt(R* delta) (contact/hertz_spring.hpp, ModeScale): the power
// iteration and the weighted-degree bound d_i + d_j (integrate/stability.hpp) against the
// dense weighted L.
template <int D>
void expect_weighted_spectrum_brackets_largest_eigenvalue(double phi) {
  protocol::Packing<D> packing = small_jammed_packing<D>(phi);
  ContactSet<D> contacts;
  find_contacts(packing.particles, packing.box, contacts);
  const auto& radius = packing.particles.radius;
  const auto hertz_weight = [](double overlap, double ri, double rj) {
    contact::ContactRecord record;
    record.overlap = overlap;
    record.radius_i = ri;
    record.radius_j = rj;
    return contact::HertzDashpotContact::mode_weight(record);
  };
  const ContactSpectrum spectrum = contact_spectrum<D>(
      packing.particles.size(), contacts,
      [&](std::uint32_t i, std::uint32_t j, double overlap) {
        return hertz_weight(overlap, radius[i], radius[j]);
      },
      5000, 1e-13);
  const Eigen::MatrixXd matrix = dense_contact_matrix(packing, hertz_weight);
  const double largest =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(matrix, Eigen::EigenvaluesOnly)
          .eigenvalues()
          .maxCoeff();
  // The bound is max over contacts of d_i + d_j, d_i = sum of grain i's weights = the trace of
  // its diagonal block (each contact adds w n n^T, of trace w); a contact is a nonzero
  // off-diagonal block.
  const auto n = static_cast<Eigen::Index>(packing.particles.size());
  std::vector<double> degree(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    degree[static_cast<std::size_t>(i)] = matrix.block(i * D, i * D, D, D).trace();
  }
  double bound = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      if (matrix.block(i * D, j * D, D, D).cwiseAbs().maxCoeff() > 0.0) {
        bound = std::max(bound,
                         degree[static_cast<std::size_t>(i)] + degree[static_cast<std::size_t>(j)]);
      }
    }
  }
  EXPECT_NEAR(spectrum.upper, bound, 1e-12 * bound);
  std::cout << "[spectrum] Hertz D=" << D << " exact=" << largest << " lower=" << spectrum.lower
            << " upper=" << spectrum.upper << "\n";
  ASSERT_GT(spectrum.contacts, packing.particles.size());
  EXPECT_LE(spectrum.lower, largest * (1.0 + 1e-12));
  EXPECT_GE(spectrum.lower, largest * (1.0 - 1e-4));
  EXPECT_GE(spectrum.upper, largest);
}

TEST(ContactSpectrum, WeightedBracketsTheLargestEigenvalue2D) {
  expect_weighted_spectrum_brackets_largest_eigenvalue<2>(0.86);
}
TEST(ContactSpectrum, WeightedBracketsTheLargestEigenvalue3D) {
  expect_weighted_spectrum_brackets_largest_eigenvalue<3>(0.7);
}

TEST(ContactSpectrum, BracketsTheLargestEigenvalue2D) {
  expect_spectrum_brackets_largest_eigenvalue<2>(0.86);
}
TEST(ContactSpectrum, BracketsTheLargestEigenvalue3D) {
  expect_spectrum_brackets_largest_eigenvalue<3>(0.7);
}

TEST(ContactSpectrum, NoContactsNoEigenvalue) {
  auto particles = testing::grains_at<3>({{1.0, 1.0, 1.0}, {5.0, 5.0, 5.0}}, {0.5, 0.5});
  ContactSet<3> contacts;
  find_contacts(particles, Box<3>::cube(10.0), contacts);
  const ContactSpectrum spectrum = contact_spectrum<3>(2, contacts);
  EXPECT_EQ(spectrum.contacts, 0u);
  EXPECT_EQ(spectrum.lower, 0.0);
  StabilityCheck check;
  EXPECT_STREQ(check.verdict(), "not checked");
  check.checked = true;
  check.spectrum = spectrum;
  check.eigenvalue_limit = 1.0;
  EXPECT_STREQ(check.verdict(), "stable");
  // A list due for a rebuild may have missed the contacts: no proof of stability then.
  check.upper_bound_valid = false;
  EXPECT_STREQ(check.verdict(), "estimated stable");
}

TEST(StabilityCheck, VerdictFromTheBounds) {
  StabilityCheck check;
  check.checked = true;
  check.spectrum.contacts = 10;
  check.eigenvalue_limit = 5.0;
  check.spectrum.lower = 3.0;
  check.spectrum.upper = 4.0;
  EXPECT_STREQ(check.verdict(), "stable");
  check.spectrum.upper = 6.0;
  EXPECT_STREQ(check.verdict(), "estimated stable");
  check.spectrum.lower = 5.0;  // at the limit: the mode's radius is 1, not below
  EXPECT_STREQ(check.verdict(), "unstable");
  check.spectrum.lower = 3.0;
  check.spectrum.upper = 4.0;
  check.upper_bound_valid = false;
  EXPECT_STREQ(check.verdict(), "estimated stable");
  // A frictional law's linearised step decides alone (integrate/frictional_stability.hpp): the
  // scalar modes assume the plain fixed point, not the relaxed corrections.
  check.frictional = true;
  check.frictional_growth = kFrictionalAmplified;
  EXPECT_STREQ(check.verdict(), "estimated stable");
  check.spectrum.lower = 6.0;
  EXPECT_STREQ(check.verdict(), "estimated stable");
  check.frictional_growth = 1.01;
  EXPECT_STREQ(check.verdict(), "unstable");
}

// Dashpot alone, one correction relaxed by theta = 1 / (1 + h/2) (h = c dt): the prediction
// P1 = theta (U + A0/2) + (1 - theta) P0 with A0 = -h P0 is theta U whatever P0 is, the implicit
// midpoint velocity U / (1 + h/2) exactly. So A = -h U / (1 + h/2), the map's eigenvalues are 1
// (the position), (1 - h/2) / (1 + h/2) and 0: stable for every h, where the plain fixed point
// is unstable beyond h = 2 (DashpotAloneLimitsDerivedByHand).
TEST(StepMap, RelaxedCorrectionIsTheImplicitMidpointDerivedByHand) {
  for (const double h : {0.5, 3.0, 10.0}) {
    const double theta = 1.0 / (1.0 + 0.5 * h);
    const std::array<double, 9> map = step_map(0.0, h, 1, theta);
    Eigen::Matrix3d matrix;
    for (int row = 0; row < 3; ++row) {
      for (int column = 0; column < 3; ++column) matrix(row, column) = map[row * 3 + column];
    }
    Eigen::Vector3d moduli =
        Eigen::EigenSolver<Eigen::Matrix3d>(matrix, false).eigenvalues().cwiseAbs();
    std::sort(moduli.data(), moduli.data() + 3);
    EXPECT_NEAR(moduli[0], 0.0, 1e-12) << h;
    EXPECT_NEAR(moduli[1], std::abs(1.0 - 0.5 * h) / (1.0 + 0.5 * h), 1e-12) << h;
    EXPECT_NEAR(moduli[2], 1.0, 1e-12) << h;
    EXPECT_NEAR(step_map_spectral_radius(0.0, h, 1, theta), 1.0, 1e-12) << h;
    if (h > 2.0) {
      EXPECT_GT(step_map_spectral_radius(0.0, h, 1), 1.0 + 1e-3) << h;
    }
  }
}

}  // namespace
}  // namespace granrheo
