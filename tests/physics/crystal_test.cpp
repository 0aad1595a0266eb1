// Pressure and shear modulus of compressed monodisperse crystals against lattice sums.
//
// All grains have diameter sigma = 1 and nearest-neighbor distance r < 1, so every bond carries
// the elastic force F = k (1 - r); next-nearest neighbors (r sqrt(2) in fcc, r sqrt(3) in the
// triangular lattice) are beyond sigma + skin. Velocities and strain rate are zero, so the
// dashpot force vanishes: S_dis = 0 and S = S_el (velocity_corrections = 0, so the force loop
// sees exactly v = 0).
//
// Pressure (observe/stress.hpp): P = (1/(d V)) sum_bonds r . f = (1/d) n (b r F) with b bonds
// per grain (half the coordination number):
//   3D fcc, 12 neighbors, b = 6, n = 4 / a^3 = sqrt(2) / r^3 (a = r sqrt(2)):  P = 2 n r F
//   2D triangular, 6 neighbors, b = 3, n = 2 / (sqrt(3) r^2):                 P = 3/2 n r F
//
// Shear stress under an affine simple shear x -> x + gamma y (grains displaced, Lees-Edwards
// boundary at the same constant strain): S = -(1/V) sum_bonds r_x f_y with
// f = k (sigma - |r|) r / |r|. With r_x -> r_x + gamma r_y and d|r|/dgamma = r_x r_y / |r|,
//   d(r_x f_y)/dgamma = F r_y^2 / r - k r_x^2 r_y^2 / r^2 - F r_x^2 r_y^2 / r^3,
// so, at gamma = 0 where every sum of r_x r_y vanishes by symmetry,
//   dS/dgamma = (1/V) sum_bonds [k r_x^2 r_y^2 / r^2 + F r_x^2 r_y^2 / r^3 - F r_y^2 / r].
// fcc with cube axes along x, y, z; the 6 bonds per grain (r / sqrt(2)) (1, +-1, 0), (1, 0, +-1),
// (0, 1, +-1): only the two (1, +-1, 0) have r_x r_y != 0 (r_x^2 = r_y^2 = r^2 / 2); four have
// r_y^2 = r^2 / 2. Per grain: k r^2 / 2 + F r / 2 - 2 F r, so
//   S / gamma = n (k r^2 / 2 - 3 F r / 2).
// Triangular lattice with rows along x; bonds r (1, 0), r (1/2, +-sqrt(3)/2): the two oblique
// bonds have r_x^2 = r^2 / 4, r_y^2 = 3 r^2 / 4. Per grain: 3 k r^2 / 8 + 3 F r / 8 - 3 F r / 2:
//   S / gamma = n (3 k r^2 / 8 - 9 F r / 8).
// Both lattices are centrosymmetric, so S is odd in gamma and the linear formula is exact up to
// O(gamma^2) relative: 1e-12 at gamma = 1e-6. Round-off in the bond vectors (positions of
// size ~L, displacements gamma r_y ~ 1e-6) limits the relative accuracy of S / gamma to ~1e-9;
// the tolerance is 1e-6. P is compared with 1e-12 relative.
//
// Accumulated strain: shearing fcc by gamma = 2 maps the lattice onto itself (the site
// (i, j, k) a / 2 with i + j + k even goes to (i + 2 j, j, k) a / 2), and shearing the
// triangular lattice (sites (r (i + j / 2), j r sqrt(3) / 2)) by 2 / sqrt(3) shifts row j by
// j r, i.e. by whole bonds. So the stress at 2 + gamma (fcc) and 2 / sqrt(3) + gamma
// (triangular) equals the stress at gamma: this checks the Lees-Edwards image offset
// gamma L_y mod L_x at large strain (for the 10-row triangular box the offset is 10 r, which is
// 2 r modulo L_x = 8 r: the images are shifted by a nontrivial amount).
//
// Slow steady shear (gamma = gamma_dot t, gamma_dot = 1e-5, with eta = 1) up to gamma = 1e-3,
// far below yield (a bond's length changes by ~gamma r / 2, against an overlap 1 - r = 0.05):
// the SLLOD equations (paper eqs. 3-4) give the full velocity p/m + gamma_dot y e_x, so grains
// at the lattice sites with p = 0 already move affinely from t = 0, and in a Bravais lattice the
// affine motion is an exact solution: every bond r of a grain has a partner -r with the same
// overlap and the same normal velocity gamma_dot r_x r_y / |r|, so the elastic and the dashpot
// forces on every grain cancel, p stays 0 and S_kin = 0. There is no start-up transient to wait
// for (a lab-frame start, grains at rest and the boundary moving, would have one, decaying on the
// damping time m / (eta Z) of the contact network); the test checks that the peculiar velocities
// stay at round-off: bond vectors rounded to ~1e-15 L leave forces of ~1e-15 k L unbalanced,
// which the dashpots hold at velocities ~1e-15 L k / (eta Z) ~ 1e-15; the bound is 1e-13, 2e-9
// of the streaming velocity gamma_dot L_y. So the stress is that of the affine lattice at every
// step. The drift adds the exact strain increment times y (integrate/sllod_leapfrog.hpp), so the
// sites are at x + gamma_n y whatever dt.
// Dashpot stress of the affine motion: f_dis = -eta gamma_dot (r_x r_y / r) n, so
//   S_dis = -(1/V) sum_bonds r_x f_dis,y = (eta gamma_dot / V) sum_bonds r_x^2 r_y^2 / r^2,
// the lattice sum of the k r_x^2 r_y^2 / r^2 term of dS/dgamma with k -> eta gamma_dot:
//   fcc: S_dis = n eta gamma_dot r^2 / 2,   triangular: S_dis = n eta gamma_dot 3 r^2 / 8,
// at gamma_dot = 1e-5 1.2% of S at gamma = 1e-3 and 5.6% at 2e-4 for both lattices.
// Nonlinearity: expanding the bond sums in gamma (S_el is odd, S_dis / gamma_dot even),
//   fcc:        S_el = G gamma + sqrt(2) k sigma / (16 r^2) gamma^3 + O(gamma^5),
//               S_dis = n eta gamma_dot (r^2 / 2) (1 + gamma^2 / 2 + O(gamma^4)),
//   triangular: S_el = G gamma - 9 sqrt(3) k sigma / (128 r) gamma^3 + O(gamma^5),
//               S_dis = n eta gamma_dot 3 r^2 / 8 (1 + O(gamma^4)),
// i.e. relative cubic terms of 0.16 gamma^2 (fcc) and -0.35 gamma^2 (triangular) at r = 0.95:
// at most 3.5e-7 at gamma = 1e-3. The test compares S with the linear prediction
// G gamma + S_dis to 1.5 times that cubic term plus round-off, and with the prediction including
// the cubic term to round-off alone: 1e-8 of S (positions of size L ~ 5 take 500 strain
// increments, each rounded to ~1e-15: at most ~4e-13 in all against bond displacements
// gamma r_y >= 1.3e-4, i.e. <= 3e-9 relative; the O(gamma^5) terms are 1e-13 relative).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

#include "protocol/simulation.hpp"
#include "support.hpp"

namespace granrheo {
namespace {

constexpr double kDistance = 0.95;          // nearest-neighbor distance r
constexpr double kForce = 1.0 - kDistance;  // F = k (sigma - r), k = 1

using Crystal3 = testing::Crystal<3>;
using Crystal2 = testing::Crystal<2>;
Crystal3 fcc(int cells) { return testing::fcc(cells, kDistance); }
Crystal2 triangular(int per_row, int rows) { return testing::triangular(per_row, rows, kDistance); }

struct Measured {
  StressSample stress;
  double max_acceleration = 0.0;
};

template <int D>
Measured measure(std::vector<Vec<D>> sites, const Box<D>& box, double gamma) {
  for (auto& site : sites) site[0] += gamma * site[1];
  auto particles = testing::grains_at<D>(sites, std::vector<double>(sites.size(), 0.5));
  LeesEdwards<D> boundary(
      box, [gamma](double) { return gamma; }, [](double) { return 0.0; });
  protocol::Simulation<D> simulation(std::move(particles), std::move(boundary),
                                     contact::spring_dashpot(1.0, 1.0), 1e-3, 0.3, 0);
  Measured measured;
  measured.stress = simulation.step_observed(0);
  for (std::size_t i = 0; i < simulation.particles.size(); ++i) {
    for (int d = 0; d < D; ++d) {
      measured.max_acceleration =
          std::max(measured.max_acceleration, std::abs(simulation.particles.acceleration[d][i]));
    }
  }
  return measured;
}

void expect_static_parts(const Measured& m, double coordination, double modulus_scale) {
  EXPECT_EQ(m.stress.shear_stress_dissipative, 0.0);
  // The kinetic part comes from the full-step velocity (dt/2) a of the residual forces, |a| below
  // 1e-12 of the force scale (checked below): m v_x v_y ~ 1e-30 per grain. Where the elastic part
  // cancels to an exact zero (the unstrained lattice), only that remains.
  EXPECT_NEAR(m.stress.shear_stress, m.stress.shear_stress_elastic,
              1e-15 * std::abs(m.stress.shear_stress_elastic) + 1e-28 * modulus_scale);
  EXPECT_DOUBLE_EQ(m.stress.contact_number, coordination);
  // A Bravais lattice under affine strain is in equilibrium: every bond r has a partner -r.
  EXPECT_LT(m.max_acceleration, 1e-12 * modulus_scale);
}

const double kFccDensity = std::sqrt(2.0) / std::pow(kDistance, 3);
const double kFccPressure = 2.0 * kFccDensity * kDistance * kForce;
const double kFccModulus = kFccDensity * (0.5 * kDistance * kDistance - 1.5 * kForce * kDistance);

TEST(Crystal, FccPressureAndZeroShearStress) {
  const Crystal3 c = fcc(4);
  const Measured m = measure<3>(c.sites, c.box, 0.0);
  std::cout << "[crystal] fcc P=" << m.stress.pressure << " expected " << kFccPressure
            << " relative error " << m.stress.pressure / kFccPressure - 1.0 << "\n";
  EXPECT_NEAR(m.stress.pressure, kFccPressure, 1e-12 * kFccPressure);
  EXPECT_NEAR(m.stress.shear_stress, 0.0, 1e-14 * kFccPressure);
  EXPECT_NEAR(m.stress.elastic_energy, c.sites.size() * 6 * 0.5 * kForce * kForce,
              1e-12 * c.sites.size() * kForce * kForce);
  expect_static_parts(m, 12.0, kForce);
}

void expect_fcc_modulus(double base_strain) {
  const double gamma = 1e-6;
  const Crystal3 c = fcc(4);
  const Measured m = measure<3>(c.sites, c.box, base_strain + gamma);
  std::cout << "[crystal] fcc strain " << base_strain << "+" << gamma
            << " S/gamma=" << m.stress.shear_stress / gamma << " expected " << kFccModulus
            << " relative error " << m.stress.shear_stress / gamma / kFccModulus - 1.0 << "\n";
  EXPECT_NEAR(m.stress.shear_stress / gamma, kFccModulus, 1e-6 * kFccModulus);
  EXPECT_NEAR(m.stress.pressure, kFccPressure, 1e-9 * kFccPressure);
  expect_static_parts(m, 12.0, kForce);
}

TEST(Crystal, FccAffineShearModulus) { expect_fcc_modulus(0.0); }

TEST(Crystal, FccAffineShearModulusAfterStrainTwo) { expect_fcc_modulus(2.0); }

const double kTriangularDensity = 2.0 / (std::sqrt(3.0) * kDistance * kDistance);
const double kTriangularPressure = 1.5 * kTriangularDensity * kDistance * kForce;
const double kTriangularModulus =
    kTriangularDensity * (3.0 / 8.0 * kDistance * kDistance - 9.0 / 8.0 * kForce * kDistance);

TEST(Crystal, TriangularPressureAndZeroShearStress) {
  const Crystal2 c = triangular(8, 10);
  const Measured m = measure<2>(c.sites, c.box, 0.0);
  std::cout << "[crystal] triangular P=" << m.stress.pressure << " expected " << kTriangularPressure
            << " relative error " << m.stress.pressure / kTriangularPressure - 1.0 << "\n";
  EXPECT_NEAR(m.stress.pressure, kTriangularPressure, 1e-12 * kTriangularPressure);
  EXPECT_NEAR(m.stress.shear_stress, 0.0, 1e-14 * kTriangularPressure);
  EXPECT_NEAR(m.stress.elastic_energy, c.sites.size() * 3 * 0.5 * kForce * kForce,
              1e-12 * c.sites.size() * kForce * kForce);
  expect_static_parts(m, 6.0, kForce);
}

void expect_triangular_modulus(double base_strain) {
  const double gamma = 1e-6;
  const Crystal2 c = triangular(8, 10);
  const Measured m = measure<2>(c.sites, c.box, base_strain + gamma);
  std::cout << "[crystal] triangular strain " << base_strain << "+" << gamma
            << " S/gamma=" << m.stress.shear_stress / gamma << " expected " << kTriangularModulus
            << " relative error " << m.stress.shear_stress / gamma / kTriangularModulus - 1.0
            << "\n";
  EXPECT_NEAR(m.stress.shear_stress / gamma, kTriangularModulus, 1e-6 * kTriangularModulus);
  EXPECT_NEAR(m.stress.pressure, kTriangularPressure, 1e-9 * kTriangularPressure);
  expect_static_parts(m, 6.0, kForce);
}

TEST(Crystal, TriangularAffineShearModulus) { expect_triangular_modulus(0.0); }

TEST(Crystal, TriangularAffineShearModulusAfterOneBondShiftPerRow) {
  expect_triangular_modulus(2.0 / std::sqrt(3.0));
}

struct ShearedLattice {
  double modulus;         // G = dS_el / dgamma at gamma = 0 (above)
  double cubic;           // coefficient of gamma^3 in S_el
  double dashpot;         // S_dis / (eta gamma_dot) at gamma = 0
  double dashpot_square;  // relative gamma^2 coefficient of S_dis
};

// Shears the lattice at gamma_dot = 1e-5 (dt = 0.2) to gamma = 1e-3 and compares S at
// gamma = 2e-4, 4e-4, ..., 1e-3 with the affine prediction (header).
template <int D>
void expect_affine_steady_shear(const std::vector<Vec<D>>& sites, const Box<D>& box,
                                const ShearedLattice& lattice, const char* name) {
  const double rate = 1e-5, dt = 0.2, eta = 1.0;
  auto particles = testing::grains_at<D>(sites, std::vector<double>(sites.size(), 0.5));
  LeesEdwards<D> boundary(
      box, [rate](double t) { return rate * t; }, [rate](double) { return rate; });
  protocol::Simulation<D> simulation(std::move(particles), std::move(boundary),
                                     contact::spring_dashpot(1.0, eta), dt, 0.3);
  const Step every = 100;  // strain 2e-4
  const Step steps = 500;  // strain 1e-3
  double max_velocity = 0.0;
  for (Step n = 0; n <= steps; ++n) {
    if (n % every != 0 || n == 0) {
      simulation.step(n);
    } else {
      const StressSample s = simulation.step_observed(n);
      const double gamma = simulation.boundary.strain();
      const double dissipative =
          eta * rate * lattice.dashpot * (1.0 + lattice.dashpot_square * gamma * gamma);
      const double linear = lattice.modulus * gamma + eta * rate * lattice.dashpot;
      const double cubic = lattice.cubic * gamma * gamma * gamma;
      const double expected = lattice.modulus * gamma + cubic + dissipative;
      std::cout << "[crystal] " << name << " steady shear gamma=" << gamma
                << " S=" << s.shear_stress << " S_dis=" << s.shear_stress_dissipative
                << " S/(G gamma + S_dis,0) - 1=" << s.shear_stress / linear - 1.0
                << " S/prediction - 1=" << s.shear_stress / expected - 1.0 << "\n";
      // The linear prediction, to 1.5 times the cubic term (header) plus round-off.
      EXPECT_NEAR(s.shear_stress, linear, 1.5 * std::abs(cubic) + 1e-8 * std::abs(linear));
      // With the cubic term and S_dis's gamma^2 term: round-off only (header).
      EXPECT_NEAR(s.shear_stress, expected, 1e-8 * std::abs(expected));
      EXPECT_NEAR(s.shear_stress_dissipative, dissipative, 1e-8 * dissipative);
      // Affine motion: no kinetic stress (peculiar velocities at round-off, checked below).
      EXPECT_LT(std::abs(s.shear_stress_kinetic), 1e-20);
    }
    for (int d = 0; d < D; ++d) {
      for (double v : simulation.particles.velocity[d]) {
        max_velocity = std::max(max_velocity, std::abs(v));
      }
    }
  }
  std::cout << "[crystal] " << name << " steady shear max |peculiar velocity|=" << max_velocity
            << "\n";
  EXPECT_LT(max_velocity, 1e-13);  // round-off (header)
}

TEST(Crystal, FccAffineStressUnderSlowSteadyShear) {
  const Crystal3 c = fcc(4);
  const double n = kFccDensity, r = kDistance;
  expect_affine_steady_shear<3>(
      c.sites, c.box, {kFccModulus, std::sqrt(2.0) / (16.0 * r * r), n * r * r / 2.0, 0.5}, "fcc");
}

TEST(Crystal, TriangularAffineStressUnderSlowSteadyShear) {
  const Crystal2 c = triangular(8, 10);
  const double n = kTriangularDensity, r = kDistance;
  expect_affine_steady_shear<2>(
      c.sites, c.box,
      {kTriangularModulus, -9.0 * std::sqrt(3.0) / (128.0 * r), n * 3.0 * r * r / 8.0, 0.0},
      "triangular");
}

}  // namespace
}  // namespace granrheo
